#pragma once
// A finished frame as ROS 2 messages (docs/robotics.md): what the MCAP recording
// (ros_recording.hpp) writes and the live Foxglove feed sends. One topic per stream:
//
//   /tf                        tf2_msgs/msg/TFMessage        world -> camera
//   /camera/pose               geometry_msgs/msg/PoseStamped the camera in the world frame
//   /trajectory                nav_msgs/msg/Path             every pose so far, at most once per
//                                                            path_interval_s of stamp time (and after the last frame)
//   /camera/camera_info        sensor_msgs/msg/CameraInfo    the intrinsics used, at the model input's size
//   /camera/image/compressed   sensor_msgs/msg/CompressedImage  JPEG of the model input
//   /camera/depth              sensor_msgs/msg/Image         32FC1, metres (0: masked)
//   /camera/confidence         sensor_msgs/msg/Image         32FC1, the depth confidence
//   /points                    sensor_msgs/msg/PointCloud2   x y z rgb (float32), world frame
//
//   RosFrameMessages ros(options);
//   for (const RosTopic& t : ros.topics()) advertise(t);
//   for (RosMessage& m : ros.messages(frame)) send(m);   // per finished frame, in order
//   for (RosMessage& m : ros.closing_messages()) send(m);  // after the last frame
//
// The camera frame is an optical frame (x right, y down, z forward: OpenCV's axes, ROS's
// "_optical_frame" convention); the world frame is the first camera's.
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "io/formats/frame_result.hpp"
#include "io/formats/point_selection.hpp"
#include "io/formats/ros_message.hpp"

namespace longstream::io {

// Where a frame's stamp comes from.
enum class RosStamps {
  Capture,  // live sources: when the frame was captured (FrameResult::capture_unix_s)
  Source,   // files: a video frame's timestamp; an image's position in the folder / fps
};

struct RosFrameOptions {
  std::string world_frame = "world";
  std::string camera_frame = "camera";
  RosStamps stamps = RosStamps::Source;
  double fps = 30;               // image folders: stamp = position / fps
  PointFilter point_filter;      // select_points, as the run's point outputs
  size_t max_points = 50000;     // /points per frame; over it NumPy's choice, seeded with the frame index
  double path_interval_s = 1;    // /trajectory at most this often (stamp time)
  int jpeg_quality = 90;
};

// The schemas (ros2msg text of the public ROS 2 definitions' fields).
const RosSchema& tf_message_schema();
const RosSchema& pose_stamped_schema();
const RosSchema& path_schema();
const RosSchema& camera_info_schema();
const RosSchema& compressed_image_schema();
const RosSchema& image_schema();
const RosSchema& point_cloud2_schema();

class RosFrameMessages {
 public:
  explicit RosFrameMessages(RosFrameOptions options);
  RosFrameMessages(const RosFrameMessages&) = delete;
  RosFrameMessages& operator=(const RosFrameMessages&) = delete;

  // Every topic, in a fixed order; the messages point into this list.
  const std::vector<RosTopic>& topics() const { return topics_; }
  // The frame's messages, each topic at most once (images and points only when the frame
  // has them; /trajectory when due).
  std::vector<RosMessage> messages(const FrameResult& frame);
  // The last /trajectory, when the last frame's was not sent.
  std::vector<RosMessage> closing_messages();

  uint64_t stamp_ns(const FrameResult& frame) const;
  const RosFrameOptions& options() const { return options_; }

  // The path so far (64 bytes a frame) for a checkpoint; restore() continues it.
  void save(std::ostream& state) const;
  void restore(std::istream& state);

 private:
  struct PathPose {
    uint64_t stamp_ns;
    double position[3];
    double orientation[4];  // x y z w
  };
  RosMessage path_message(uint64_t stamp_ns) const;
  RosFrameOptions options_;
  std::vector<RosTopic> topics_;
  std::vector<PathPose> path_;
  bool path_sent_ = true;        // the path's last pose is in a sent /trajectory
  uint64_t last_path_ns_ = 0;
  bool any_path_ = false;
};

}  // namespace longstream::io
