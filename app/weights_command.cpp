// `impulse weights init|info`: make randomly initialized weights in the weights
// format, and print what a weights file holds.
#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "io/output_error.hpp"
#include "io/weights_file.hpp"

namespace impulse::app {

void add_weights_command(CLI::App& app, WeightsArgs* a) {
  CLI::App* w = app.add_subcommand("weights", "Create or inspect network weights files");
  w->require_subcommand(1);
  CLI::App* init = w->add_subcommand("init", "Write randomly initialized (untrained) weights");
  init->add_option("--model", a->model, "momentum-gnn or mgn")->required()
      ->check(CLI::IsMember({"momentum-gnn", "mgn"}));
  init->add_option("--body", a->body, "solid or shell")->required()->check(CLI::IsMember({"solid", "shell"}));
  init->add_option("--latent", a->latent, "Latent size (default 128)")->check(CLI::Range(1, 4096));
  init->add_option("--layers", a->layers, "Message-passing layers (default 10)")->check(CLI::Range(1, 200));
  init->add_option("--seed", a->seed, "Random seed (default 0)");
  init->add_option("--scale", a->scale, "Multiplies the decoders' last layer (default 1)");
  init->add_option("--out", a->out, "Output file (.h5)")->required();
  init->add_flag("--force", a->force, "Overwrite an existing file");
  CLI::App* info = w->add_subcommand("info", "Print what a weights file holds");
  info->add_option("file", a->file, "Weights file")->required();
}

int weights_command(const CLI::App& app, const WeightsArgs& a) {
  const CLI::App* w = app.get_subcommand("weights");
  try {
    if (w->got_subcommand("init")) {
      if (std::filesystem::exists(a.out) && !a.force) {
        std::fprintf(stderr, "impulse weights init: %s exists; pass --force to overwrite it\n", a.out.c_str());
        return kInvalidInput;
      }
      const NetworkWeights weights = random_weights(
          a.model == "mgn" ? NetworkKind::MeshGraphNet : NetworkKind::MomentumGnn,
          a.body == "shell" ? NetworkBody::Shell : NetworkBody::Solid, a.latent, a.layers, a.seed, a.scale);
      write_weights(a.out, weights);
      std::printf("wrote %s: untrained %s %s network, latent %d, %d layers, seed %u\n", a.out.c_str(),
                  a.model.c_str(), a.body.c_str(), a.latent, a.layers, a.seed);
      return kOk;
    }
    const NetworkWeights weights = read_weights(a.file);
    long params = 0;
    auto count = [&](const Mlp& m) {
      params += m.hidden.weight.size() + m.hidden.bias.size() + m.output.weight.size() + m.output.bias.size() +
                m.norm.gamma.size() + m.norm.beta.size();
    };
    count(weights.node_encoder);
    count(weights.edge_encoder);
    for (const auto& L : weights.layers) {
      count(L.edge);
      count(L.node);
      count(L.stretch);
      count(L.bend);
    }
    count(weights.decoder);
    std::printf("%s: %s network for %ss\n", a.file.c_str(), to_string(weights.kind).c_str(),
                to_string(weights.body).c_str());
    std::printf("latent %d, %d layers, %ld parameters%s\n", weights.latent, weights.layer_count(), params,
                weights.rest_anchored ? ", rest-anchored (docs/neural.md)" : "");
    std::string nf, ef;
    for (const auto& f : weights.node_features) nf += (nf.empty() ? "" : ", ") + f;
    for (const auto& f : weights.edge_features) ef += (ef.empty() ? "" : ", ") + f;
    std::printf("node features: %s\nedge features: %s\n", nf.c_str(), ef.c_str());
    std::printf("trained ranges:\n");
    for (const auto& [k, r] : weights.ranges) std::printf("  %-16s [%g, %g]\n", k.c_str(), r.lo, r.hi);
    std::printf("recipe: %s\nprovenance: %s\n", weights.recipe.dump().c_str(), weights.provenance.dump().c_str());
    return kOk;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "impulse weights: output failed: %s; nothing was written\n", e.what());
    return kOutputFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "impulse weights: %s\n", e.what());
    return kInvalidInput;
  }
}

}  // namespace impulse::app
