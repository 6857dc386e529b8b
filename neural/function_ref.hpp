#pragma once
// A non-owning reference to a callable, for callbacks a kernel calls many
// times while the caller's lambda is alive (C++26's std::function_ref, until
// GCC has it). std::function would copy the lambda, and one that captures
// more than two words goes to the heap: an allocation per call of the
// kernel, inside a step (docs/neural.md, "no allocation after the first
// step").
#include <memory>
#include <type_traits>
#include <utility>

namespace impulse {

template <class Signature>
class FunctionRef;

template <class R, class... Args>
class FunctionRef<R(Args...)> {
 public:
  /// Refers to nothing: operator bool is false and calling it is undefined.
  FunctionRef() = default;
  /// Refers to f, which must outlive every call through this reference.
  template <class F, class = std::enable_if_t<!std::is_same_v<std::decay_t<F>, FunctionRef>>>
  FunctionRef(F&& f)  // NOLINT(google-explicit-constructor): stands in for a lambda argument
      : object_(const_cast<void*>(static_cast<const void*>(std::addressof(f)))),
        call_([](void* object, Args... args) -> R {
          return (*static_cast<std::remove_reference_t<F>*>(object))(std::forward<Args>(args)...);
        }) {}

  explicit operator bool() const { return call_ != nullptr; }
  R operator()(Args... args) const { return call_(object_, std::forward<Args>(args)...); }

 private:
  void* object_ = nullptr;
  R (*call_)(void*, Args...) = nullptr;
};

}  // namespace impulse
