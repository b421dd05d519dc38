#pragma once
// One ROS 2 message as a recording (MCAP, io/formats/mcap_writer.*) and the live Foxglove
// feed (cli/foxglove/) carry it: the topic, the message type with its ros2msg definition
// (MCAP's schema record, Foxglove's advertisement) and the CDR-encoded body.
//
// The schemas are static objects (one per message type, io/writers/ros_frame_messages.*
// defines them), so a channel is identified by topic and the schema by pointer.
#include <cstdint>
#include <string>
#include <vector>

namespace longstream::io {

struct RosSchema {
  std::string name;        // "sensor_msgs/msg/Image"
  std::string definition;  // ros2msg text: the type's fields, then each dependent type after a
                           // "================================================================================\nMSG: pkg/Type" line
};

struct RosTopic {
  std::string topic;  // "/camera/depth"
  const RosSchema* schema = nullptr;
};

struct RosMessage {
  const RosTopic* topic = nullptr;  // one of the topics the producer advertised
  uint64_t stamp_ns = 0;            // the frame's stamp (the header's stamp, MCAP log/publish time)
  std::vector<uint8_t> cdr;         // CDR little-endian, with the 4-byte encapsulation header
};

}  // namespace longstream::io
