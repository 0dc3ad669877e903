#pragma once
// An environment variable set for a scope (a test, or a part of one), restored as it was at its end. Children
// started meanwhile inherit it: the wire layer reads SWARM_TRANSPORT and SWARM_SHM_TRANSPORT in every process.
#include <cstdlib>
#include <optional>
#include <string>

namespace swarm::testing {

class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_.c_str(), old_->c_str(), 1);
    } else {
      ::unsetenv(name_.c_str());
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

}  // namespace swarm::testing
