#include "io/install_layout.hpp"

#include <cstdlib>
#include <system_error>
#include <vector>

#include <dlfcn.h>

#ifndef IMPULSE_SOURCE_DIR
#define IMPULSE_SOURCE_DIR "."
#endif
#ifndef IMPULSE_BINARY_DIR
#define IMPULSE_BINARY_DIR "."
#endif

namespace impulse {
namespace {

/// The running program's path (empty if /proc/self/exe cannot be read).
std::filesystem::path running_program() {
  std::error_code ec;
  return std::filesystem::read_symlink("/proc/self/exe", ec);
}

/// <prefix>/share/impulse for a program running as <prefix>/bin/NAME, when it exists.
std::filesystem::path installed_data_dir() {
  const std::filesystem::path exe = running_program();
  if (exe.empty() || exe.parent_path().filename() != "bin") return {};
  const std::filesystem::path data = exe.parent_path().parent_path() / "share" / "impulse";
  std::error_code ec;
  return std::filesystem::is_directory(data / "assets", ec) ? data : std::filesystem::path{};
}

constexpr const char* kFileReader = "impulse-file-reader";
constexpr const char* kMshReader = "impulse-msh-reader";

/// The reader program's name for files of `kind`.
const char* reader_name(const std::string& kind) { return kind == "msh" ? kMshReader : kFileReader; }

/// The shared object or program this code was loaded from (the Python
/// extension, when the bindings call it).
std::filesystem::path loaded_module() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&loaded_module), &info) == 0 || info.dli_fname == nullptr) return {};
  return info.dli_fname;
}

std::vector<std::filesystem::path> file_reader_candidates(const std::string& kind) {
  const char* name = reader_name(kind);
  std::vector<std::filesystem::path> places;
  if (const char* p = std::getenv("IMPULSE_FILE_READER"); p != nullptr && *p != '\0') places.push_back(p);
  if (const auto exe = running_program(); !exe.empty()) places.push_back(exe.parent_path() / name);
  if (const auto module = loaded_module(); !module.empty())  // <prefix>/share/impulse/python/_impulse.so
    places.push_back(module.parent_path().parent_path().parent_path().parent_path() / "bin" / name);
  places.push_back(std::filesystem::path(IMPULSE_BINARY_DIR) / "bin" / name);
  return places;
}

constexpr const char* kMesherModule = "impulse_mesher.so";
constexpr const char* kLevelSetModule = "impulse_level_set.so";
constexpr const char* kNlpSolverModule = "impulse_nlp_solver.so";

/// Where module `name` may be, $env first (mesher_module_file's order).
std::vector<std::filesystem::path> module_candidates(const char* name, const char* env) {
  std::vector<std::filesystem::path> places;
  if (const char* p = std::getenv(env); p != nullptr && *p != '\0') places.push_back(p);
  if (const auto exe = running_program(); !exe.empty())
    places.push_back(exe.parent_path().parent_path() / "lib" / name);
  if (const auto module = loaded_module(); !module.empty()) {
    places.push_back(module.parent_path().parent_path() / "lib" / name);  // build/python
    places.push_back(module.parent_path().parent_path().parent_path().parent_path() / "lib" /
                     name);  // <prefix>/share/impulse/python
  }
  places.push_back(std::filesystem::path(IMPULSE_BINARY_DIR) / "lib" / name);
  return places;
}

std::filesystem::path first_module_file(const char* name, const char* env) {
  std::error_code ec;
  for (const auto& p : module_candidates(name, env))
    if (std::filesystem::is_regular_file(p, ec)) return p;
  return {};
}

std::string module_search_note(const char* name, const char* env) {
  std::string note = std::string(name) + " is in none of";
  for (const auto& p : module_candidates(name, env)) note += " " + p.string();
  return note + " (build it with the impulse target, or set " + env + " to its path)";
}

}  // namespace

std::filesystem::path mesher_module_file() { return first_module_file(kMesherModule, "IMPULSE_MESHER"); }

std::string mesher_module_search_note() { return module_search_note(kMesherModule, "IMPULSE_MESHER"); }

std::filesystem::path level_set_module_file() { return first_module_file(kLevelSetModule, "IMPULSE_LEVEL_SET"); }

std::string level_set_module_search_note() { return module_search_note(kLevelSetModule, "IMPULSE_LEVEL_SET"); }

std::filesystem::path nlp_solver_module_file() { return first_module_file(kNlpSolverModule, "IMPULSE_NLP_SOLVER"); }

std::string nlp_solver_module_search_note() { return module_search_note(kNlpSolverModule, "IMPULSE_NLP_SOLVER"); }

std::filesystem::path file_reader_program(const std::string& kind) {
  std::error_code ec;
  for (const auto& p : file_reader_candidates(kind))
    if (std::filesystem::is_regular_file(p, ec)) return p;
  return {};
}

std::string file_reader_search_note(const std::string& kind) {
  std::string note = std::string("the program ") + reader_name(kind) + " is in none of";
  for (const auto& p : file_reader_candidates(kind)) note += " " + p.string();
  return note + " (build it with the impulse target, or set IMPULSE_FILE_READER to its path)";
}

std::filesystem::path impulse_data_dir() {
  if (const char* dir = std::getenv("IMPULSE_DATA_DIR"); dir != nullptr && *dir != '\0') return dir;
  static const std::filesystem::path installed = installed_data_dir();
  return installed.empty() ? std::filesystem::path(IMPULSE_SOURCE_DIR) : installed;
}

std::filesystem::path shipped_weights_dir() { return impulse_data_dir() / "assets" / "weights"; }

std::filesystem::path python_package_dir() { return impulse_data_dir() / "python"; }

}  // namespace impulse
