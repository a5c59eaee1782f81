// Embedding lucent: open the device LUCENT_DEVICE names, run a small kernel through the public
// API, and also adopt this tool's own OpenCL context/queue the way a host application would.
#include <lucent/lucent.hpp>

#include <cstdio>
#include <exception>

int main() {
  try {
    const lucent::Context ctx = lucent::Context::from_env();
    std::printf("device: %s (%s)\n", ctx.device().device_name.c_str(), ctx.device().platform_name.c_str());

    const std::vector<float> y = lucent::device_saxpy(ctx, 2.0f, {1, 2, 3, 4}, {10, 10, 10, 10});
    std::printf("saxpy 2*x+y:");
    for (float v : y) std::printf(" %g", v);
    std::printf("\n");

    // A tool with its own cl_context/cl_command_queue hands them to lucent instead.
    const lucent::Context adopted = lucent::adopt_context(lucent::native_context(ctx), lucent::native_queue(ctx));
    const std::vector<float> z = lucent::device_saxpy(adopted, -1.0f, y, y);
    std::printf("adopted context: y - y = %g %g %g %g\n", z[0], z[1], z[2], z[3]);
    return (y[3] == 18.0f && z[3] == 0.0f) ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "embed: %s\n", e.what());
    return 1;
  }
}
