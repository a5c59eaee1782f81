// The public Context and the interop entry points (adopting an embedder's context/queue).
#include "cl/runtime.hpp"
#include "lucent/cl_interop.hpp"
#include "lucent/context.hpp"

namespace lucent {

Context Context::from_env(bool profiling) {
  return open(ContextOptions{device_selector_from_env(), profiling});
}

Context Context::open(const ContextOptions& options) {
  return Context(std::make_shared<cl::Runtime>(select_device(options.selector), options.profiling));
}

const DeviceInfo& Context::device() const { return rt_->info(); }
bool Context::profiling() const { return rt_->profiling(); }

Context adopt_context(cl_context context, cl_command_queue queue) {
  return Context(std::make_shared<cl::Runtime>(context, queue));
}

cl_context native_context(const Context& ctx) { return ctx.runtime()->context(); }
cl_command_queue native_queue(const Context& ctx) { return ctx.runtime()->queue(); }
cl_device_id native_device(const Context& ctx) { return ctx.runtime()->device(); }

}  // namespace lucent
