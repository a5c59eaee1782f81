// The one public header with raw OpenCL types: adopt an embedding tool's context and queue,
// or reach the handles of a lucent Context.
#pragma once
#include "lucent/export.hpp"
#include <CL/cl.h>

#include "lucent/context.hpp"

LUCENT_API_BEGIN
namespace lucent {

/// Wraps an existing context and queue (retained; released when the last copy goes).
/// The queue must belong to the context; its device is the one lucent uses.
Context adopt_context(cl_context context, cl_command_queue queue);

cl_context native_context(const Context& ctx);
cl_command_queue native_queue(const Context& ctx);
cl_device_id native_device(const Context& ctx);

}  // namespace lucent
LUCENT_API_END
