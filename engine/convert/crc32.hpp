#pragma once
// CRC-32 (IEEE 802.3, as used by ZIP), slicing-by-8 so that verifying a multi-GB
// checkpoint costs seconds, not minutes.
#include <cstdint>
#include <span>

namespace longstream::convert {

uint32_t crc32(std::span<const uint8_t> data, uint32_t crc = 0);

}  // namespace longstream::convert
