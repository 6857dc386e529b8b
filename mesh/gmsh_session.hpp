#pragma once
// Gmsh keeps global state; every use in impulse goes through one GmshSession at
// a time (a scoped initialize/finalize pair behind a process-wide mutex) with
// Gmsh's terminal output off.
#include <mutex>

namespace impulse {

class GmshSession {
 public:
  GmshSession();
  ~GmshSession();
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

 private:
  std::unique_lock<std::mutex> lock_;
};

}  // namespace impulse
