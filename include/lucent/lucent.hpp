// Umbrella header: everything in lucent's public C++ API (every header in include/lucent/).
// A test (tests/core/test_umbrella.cpp) checks that no public header is left out.
#pragma once
#include "lucent/acquire.hpp"
#include "lucent/bench.hpp"
#include "lucent/cl_interop.hpp"
#include "lucent/context.hpp"
#include "lucent/error.hpp"
#include "lucent/export.hpp"
#include "lucent/fit.hpp"
#include "lucent/image.hpp"
#include "lucent/io.hpp"
#include "lucent/model.hpp"
#include "lucent/model_io.hpp"
#include "lucent/progress.hpp"
#include "lucent/sample.hpp"
#include "lucent/version.hpp"
