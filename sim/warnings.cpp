#include "sim/warnings.hpp"

#include <cstdio>
#include <mutex>

namespace impulse {
namespace {

std::mutex sink_mutex;
WarningSink& installed_sink() {
  static WarningSink sink;
  return sink;
}

}  // namespace

WarningSink set_warning_sink(WarningSink sink) {
  std::lock_guard<std::mutex> lock(sink_mutex);
  std::swap(installed_sink(), sink);
  return sink;
}

void report_warning(const std::string& source, const std::string& message) {
  std::lock_guard<std::mutex> lock(sink_mutex);
  if (installed_sink()) installed_sink()(source, message);
}

WarningSink stderr_warning_sink() {
  return [](const std::string& source, const std::string& message) {
    std::fprintf(stderr, "%s: warning: %s\n", source.c_str(), message.c_str());
  };
}

}  // namespace impulse
