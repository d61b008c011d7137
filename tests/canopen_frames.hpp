// Writing CAN frames in the CANopen tests: frame(0x60A, {0x2F, 0x60, ...}) as the standard's
// tables show them (COB-ID, then the data bytes; the DLC is their count).
#pragma once

#include <cstdint>
#include <initializer_list>

#include "cablekit/device/can.hpp"

namespace cablekit::testing_frames {

inline CanFrame frame(std::uint16_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  size_t i = 0;
  for (std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

}  // namespace cablekit::testing_frames
