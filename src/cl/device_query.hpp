// Internal: raw platform/device enumeration shared by discovery and the Runtime.
#pragma once
#include <CL/cl.h>

#include <utility>
#include <vector>

#include "lucent/context.hpp"

namespace lucent::cl {

std::vector<cl_platform_id> platforms();
std::vector<cl_device_id> devices_of(cl_platform_id p);
DeviceInfo describe(cl_platform_id p, cl_device_id d, int platform_index, int device_index);
/// Handles of a DeviceInfo returned by list_devices().
std::pair<cl_platform_id, cl_device_id> handles_of(const DeviceInfo& info);

}  // namespace lucent::cl
