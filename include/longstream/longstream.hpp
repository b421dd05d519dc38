#pragma once
// The public C++ API of longstream-vk: everything an application needs to run LongStream on
// a Vulkan device. See device.hpp, model.hpp, session.hpp and frame_result.hpp.
#include "longstream/device.hpp"
#include "longstream/error.hpp"
#include "longstream/frame_result.hpp"
#include "longstream/model.hpp"
#include "longstream/session.hpp"
#include "longstream/version.hpp"
