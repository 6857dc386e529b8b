#pragma once
// Warnings from the libraries (a network stepper run outside its trained
// ranges, for example): reported here, never printed by library code. The
// program decides where they go: the `impulse` program and the Python module
// print them on standard error; a library user may collect them. Without a
// sink they are dropped.
#include <functional>
#include <string>

namespace impulse {

/// Receives (source, message): source names who warns (e.g. "momentum-gnn").
using WarningSink = std::function<void(const std::string& source, const std::string& message)>;

/// Installs `sink` (empty: none) for every thread; returns the one it replaces.
WarningSink set_warning_sink(WarningSink sink);

/// Hands a warning to the installed sink, if any (thread-safe; calls to the
/// sink are serialized).
void report_warning(const std::string& source, const std::string& message);

/// A sink that prints "SOURCE: warning: MESSAGE" on standard error.
WarningSink stderr_warning_sink();

}  // namespace impulse
