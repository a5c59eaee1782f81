// `lucent devices`: every OpenCL platform/device and which one LUCENT_DEVICE selects.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fmt/core.h>

#include "commands.hpp"
#include "lucent/context.hpp"

namespace lucent::cli {

namespace {
nlohmann::json to_json(const DeviceInfo& d) {
  return {{"platform_index", d.platform_index}, {"device_index", d.device_index},
          {"platform", d.platform_name},        {"platform_version", d.platform_version},
          {"device", d.device_name},            {"device_version", d.device_version},
          {"driver_version", d.driver_version}, {"opencl_c_version", d.opencl_c_version},
          {"type", d.type},                     {"compute_units", d.compute_units},
          {"global_mem_bytes", d.global_mem_bytes}, {"local_mem_bytes", d.local_mem_bytes},
          {"max_work_group_size", d.max_work_group_size}, {"fp64", d.fp64}};
}

void run_devices(bool json) {
  const auto devices = list_devices();
  const std::string selector = device_selector_from_env();
  // select_device throws (listing the devices) when LUCENT_DEVICE matches nothing: exit non-zero.
  const DeviceInfo chosen = select_device(selector);
  if (json) {
    nlohmann::json j;
    j["selector"] = selector;
    j["devices"] = nlohmann::json::array();
    for (const auto& d : devices) {
      auto e = to_json(d);
      e["selected"] = d.platform_index == chosen.platform_index && d.device_index == chosen.device_index;
      j["devices"].push_back(e);
    }
    std::puts(j.dump(2).c_str());
    return;
  }
  fmt::print("LUCENT_DEVICE={}\n", selector.empty() ? "(unset: first GPU, else first device)" : selector);
  for (std::size_t n = 0; n < devices.size(); ++n) {
    const auto& d = devices[n];
    const bool sel = d.platform_index == chosen.platform_index && d.device_index == chosen.device_index;
    fmt::print("{} [{}] {}:{} {}  {} / {}\n", sel ? "*" : " ", n, d.platform_index, d.device_index, d.type,
               d.platform_name, d.device_name);
    fmt::print("      {} | driver {} | {}\n", d.device_version, d.driver_version, d.opencl_c_version);
    fmt::print("      {} compute units, {:.1f} GiB global, {} KiB local, max work-group {}, fp64 {}\n",
               d.compute_units, static_cast<double>(d.global_mem_bytes) / (1 << 30),
               d.local_mem_bytes / 1024, d.max_work_group_size, d.fp64 ? "yes" : "no");
  }
  fmt::print("selected: {}:{} {}\n", chosen.platform_index, chosen.device_index, chosen.device_name);
}
}  // namespace

void add_devices_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("devices", "List OpenCL platforms and devices; * marks the one LUCENT_DEVICE selects");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "Machine-readable output");
  cmd->callback([json] { run_devices(*json); });
}

}  // namespace lucent::cli
