// Umbrella header: everything in lucent's public C++ API.
#pragma once
#include "lucent/bench.hpp"
#include "lucent/cl_interop.hpp"
#include "lucent/context.hpp"
#include "lucent/error.hpp"
#include "lucent/progress.hpp"
#include "lucent/sample.hpp"
#include "lucent/version.hpp"
