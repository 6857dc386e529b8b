// `impulse validate SCENE`: check a scene and print what it would build.
#include <cstdio>

#include "app/commands.hpp"
#include "io/json_reader.hpp"
#include "contact/penalty_contact_system.hpp"
#include "scenes/scene_builder.hpp"
#include "scenes/stepper_factory.hpp"

namespace impulse::app {

void add_validate_command(CLI::App& app, std::string* scene) {
  CLI::App* v = app.add_subcommand("validate", "Check a scene file and print what it would build");
  v->add_option("scene", *scene, "Scene file (JSON)")->required();
}

int validate_command(const std::string& file) {
  BuiltScene s;
  try {
    s = load_scene(file);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "impulse validate: %s\n", e.what());
    return kInvalidInput;
  }
  // Parsing checks that a scene's weights files exist; their contents are read
  // (once each) by building the network steppers the scene configures.
  WeightsCache weights;
  for (const auto& [name, options] : s.spec.stepper_options.items()) {
    if (!options.contains("weights")) continue;
    try {
      make_stepper(name, options, "steppers." + name, &weights);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "impulse validate: %s: %s\n", file.c_str(), e.what());
      return kInvalidInput;
    }
  }
  const Model& m = s.model;
  std::printf("scene %s: valid\n", s.spec.name.c_str());
  if (!s.spec.description.empty()) std::printf("  %s\n", s.spec.description.c_str());
  std::printf("time: dt %g s, %d steps (%g s); gravity (%g, %g, %g) m/s^2\n", s.spec.dt,
              s.spec.steps, s.spec.dt * s.spec.steps, m.gravity().x(), m.gravity().y(),
              m.gravity().z());
  for (size_t b = 0; b < m.bodies().size(); ++b) {
    const Body& body = m.bodies()[b];
    double mass = m.masses().segment(body.first_vertex, body.vertex_count).sum();
    std::string energies;
    for (const auto& e : s.body_energies[b]) energies += (energies.empty() ? "" : " + ") + e;
    if (body.kind == BodyKind::Solid)
      std::printf("body %zu '%s': solid, %d vertices, %ld tets, mass %.6g kg, energies %s\n", b,
                  body.name.c_str(), body.vertex_count, long(body.tets.rows()), mass, energies.c_str());
    else
      std::printf("body %zu '%s': shell, %d vertices, %ld triangles, mass %.6g kg, energies %s\n", b,
                  body.name.c_str(), body.vertex_count, long(body.triangles.rows()), mass,
                  energies.c_str());
  }
  for (size_t p = 0; p < m.pin_groups().size(); ++p) {
    const PinGroup& g = m.pin_groups()[p];
    std::printf("pins %zu: %zu vertices of body '%s'%s\n", p, g.vertices.size(),
                m.bodies()[g.body].name.c_str(),
                std::isfinite(g.motion.release_time)
                    ? (", released at " + std::to_string(g.motion.release_time) + " s").c_str()
                    : "");
  }
  if (const auto* contact = dynamic_cast<const PenaltyContactSystem*>(m.contact())) {
    for (const auto& c : contact->colliders())
      std::printf("collider '%s': %s, friction %g\n", c->name().c_str(), c->shape().kind().c_str(),
                  c->friction());
    std::printf("contact: stiffness %g 1/s^2, thickness %g m; energies contact%s\n",
                contact->parameters().stiffness, contact->parameters().thickness,
                contact->make_step_terms(m).size() > 1 ? " + friction" : "");
  }
  std::printf("total: %d vertices, mass %.6g kg, size %.4g m; default stepper %s\n",
              m.vertex_count(), m.total_mass(), m.characteristic_length(),
              s.spec.default_stepper.c_str());
  return kOk;
}

}  // namespace impulse::app
