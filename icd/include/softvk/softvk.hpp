// softvk: a software GPU with a Vulkan-like API. Include this header to get
// the whole public API.
#pragma once

#include "softvk/array_proxy.hpp"
#include "softvk/command_buffer.hpp"
#include "softvk/device.hpp"
#include "softvk/handle.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/pipeline/math.hpp"
#include "softvk/pipeline/program.hpp"
#include "softvk/pipeline/shader.hpp"
#include "softvk/result.hpp"
#include "softvk/types.hpp"
#include "softvk/unique.hpp"
