#include "io/writers/ros_frame_messages.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/pose/camera.hpp"
#include "engine/pose/unproject.hpp"
#include "engine/random/numpy_generator.hpp"
#include "io/formats/cdr_writer.hpp"
#include "io/formats/writer_state.hpp"

namespace longstream::io {
namespace {

// ros2msg: the type's fields, then each type it uses after a separator line, as rosbag2
// writes them (the field lists of the public ROS 2 interface definitions).
struct MsgType {
  const char* name;
  const char* fields;
};
const MsgType kTime{"builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"};
const MsgType kHeader{"std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"};
const MsgType kVector3{"geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"};
const MsgType kPoint{"geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"};
const MsgType kQuaternion{"geometry_msgs/Quaternion", "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"};
const MsgType kTransform{"geometry_msgs/Transform",
                         "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n"};
const MsgType kTransformStamped{"geometry_msgs/TransformStamped",
                                "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n"};
const MsgType kPose{"geometry_msgs/Pose", "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"};
const MsgType kPoseStamped{"geometry_msgs/PoseStamped", "std_msgs/Header header\ngeometry_msgs/Pose pose\n"};
const MsgType kRoi{"sensor_msgs/RegionOfInterest",
                   "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n"};
const MsgType kPointField{"sensor_msgs/PointField",
                          "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\nuint8 UINT32=6\n"
                          "uint8 FLOAT32=7\nuint8 FLOAT64=8\n"
                          "string name\nuint32 offset\nuint8 datatype\nuint32 count\n"};

RosSchema schema(const char* name, const char* fields, std::initializer_list<const MsgType*> uses) {
  std::string text = fields;
  for (const MsgType* t : uses)
    text += std::string(80, '=') + "\nMSG: " + t->name + "\n" + t->fields;
  return {name, text};
}

constexpr uint8_t kFloat32 = 7;  // sensor_msgs/PointField FLOAT32

void stamp(CdrWriter& w, uint64_t ns) {
  w.i32(int32_t(ns / 1000000000ull));
  w.u32(uint32_t(ns % 1000000000ull));
}
void header(CdrWriter& w, uint64_t ns, const std::string& frame_id) {
  stamp(w, ns);
  w.str(frame_id);
}

struct WorldPose {
  double position[3];
  double orientation[4];  // x y z w
};
// The camera in the world (c2w), as poses/trajectory_tum.txt has it.
WorldPose world_pose(const pose::CameraW2C& w2c) {
  const pose::RigidC2W c2w = pose::camera_to_world(w2c);
  const auto q = pose::mat_to_quat(c2w.R);
  return {{c2w.position[0], c2w.position[1], c2w.position[2]}, {q.x, q.y, q.z, q.w}};
}
void pose(CdrWriter& w, const double p[3], const double q[4]) {
  for (int i = 0; i < 3; ++i) w.f64(p[i]);
  for (int i = 0; i < 4; ++i) w.f64(q[i]);
}

void float_image(CdrWriter& w, const FrameResult& f, uint64_t ns, const std::string& frame_id,
                 const std::vector<float>& values) {
  header(w, ns, frame_id);
  w.u32(uint32_t(f.height));
  w.u32(uint32_t(f.width));
  w.str("32FC1");
  w.u8(0);  // is_bigendian
  w.u32(uint32_t(f.width) * 4);
  w.sequence_length(values.size() * 4);
  w.raw(values.data(), values.size() * 4);
}

}  // namespace

const RosSchema& tf_message_schema() {
  static const RosSchema s = schema("tf2_msgs/msg/TFMessage", "geometry_msgs/TransformStamped[] transforms\n",
                                    {&kTransformStamped, &kHeader, &kTime, &kTransform, &kVector3, &kQuaternion});
  return s;
}
const RosSchema& pose_stamped_schema() {
  static const RosSchema s = schema("geometry_msgs/msg/PoseStamped", kPoseStamped.fields,
                                    {&kHeader, &kTime, &kPose, &kPoint, &kQuaternion});
  return s;
}
const RosSchema& path_schema() {
  static const RosSchema s = schema("nav_msgs/msg/Path", "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
                                    {&kHeader, &kTime, &kPoseStamped, &kPose, &kPoint, &kQuaternion});
  return s;
}
const RosSchema& camera_info_schema() {
  static const RosSchema s = schema("sensor_msgs/msg/CameraInfo",
                                    "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
                                    "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n"
                                    "uint32 binning_y\nsensor_msgs/RegionOfInterest roi\n",
                                    {&kHeader, &kTime, &kRoi});
  return s;
}
const RosSchema& compressed_image_schema() {
  static const RosSchema s = schema("sensor_msgs/msg/CompressedImage",
                                    "std_msgs/Header header\nstring format\nuint8[] data\n", {&kHeader, &kTime});
  return s;
}
const RosSchema& image_schema() {
  static const RosSchema s = schema("sensor_msgs/msg/Image",
                                    "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
                                    "uint8 is_bigendian\nuint32 step\nuint8[] data\n",
                                    {&kHeader, &kTime});
  return s;
}
const RosSchema& point_cloud2_schema() {
  static const RosSchema s = schema("sensor_msgs/msg/PointCloud2",
                                    "std_msgs/Header header\nuint32 height\nuint32 width\n"
                                    "sensor_msgs/PointField[] fields\nbool is_bigendian\nuint32 point_step\n"
                                    "uint32 row_step\nuint8[] data\nbool is_dense\n",
                                    {&kHeader, &kTime, &kPointField});
  return s;
}

namespace {
enum Topic : size_t { kTf, kPoseTopic, kPath, kCameraInfo, kImage, kDepth, kConfidence, kPoints, kTopicCount };
}

RosFrameMessages::RosFrameMessages(RosFrameOptions options) : options_(std::move(options)) {
  if (!(options_.fps > 0)) throw std::invalid_argument("ROS stamps: fps must be > 0");
  topics_ = {{"/tf", &tf_message_schema()},
             {"/camera/pose", &pose_stamped_schema()},
             {"/trajectory", &path_schema()},
             {"/camera/camera_info", &camera_info_schema()},
             {"/camera/image/compressed", &compressed_image_schema()},
             {"/camera/depth", &image_schema()},
             {"/camera/confidence", &image_schema()},
             {"/points", &point_cloud2_schema()}};
}

uint64_t RosFrameMessages::stamp_ns(const FrameResult& f) const {
  double s = 0;
  if (options_.stamps == RosStamps::Capture) s = f.capture_unix_s;
  else if (f.stem.empty()) s = f.timestamp;  // a video frame: its timestamp
  else s = double(f.source_index) / options_.fps;
  return std::isfinite(s) && s > 0 ? uint64_t(std::llround(s * 1e9)) : 0;
}

std::vector<RosMessage> RosFrameMessages::messages(const FrameResult& f) {
  const uint64_t ns = stamp_ns(f);
  const std::string& world = options_.world_frame;
  const std::string& camera = options_.camera_frame;
  std::vector<RosMessage> out;
  auto add = [&](Topic topic, CdrWriter& w) { out.push_back({&topics_[topic], ns, w.take()}); };
  const WorldPose p = world_pose(f.w2c);
  {
    CdrWriter w;
    w.sequence_length(1);
    header(w, ns, world);
    w.str(camera);
    pose(w, p.position, p.orientation);  // Transform: Vector3 then Quaternion, the same doubles
    add(kTf, w);
  }
  {
    CdrWriter w;
    header(w, ns, world);
    pose(w, p.position, p.orientation);
    add(kPoseTopic, w);
  }
  PathPose pp{ns, {}, {}};
  std::memcpy(pp.position, p.position, sizeof pp.position);
  std::memcpy(pp.orientation, p.orientation, sizeof pp.orientation);
  path_.push_back(pp);
  if (!any_path_ || double(ns - std::min(ns, last_path_ns_)) >= options_.path_interval_s * 1e9) {
    out.push_back(path_message(ns));
    last_path_ns_ = ns;
    any_path_ = true;
    path_sent_ = true;
  } else {
    path_sent_ = false;
  }
  {
    const pose::Intrinsics& k = f.camera_intrinsics();
    CdrWriter w;
    header(w, ns, camera);
    w.u32(uint32_t(f.height));
    w.u32(uint32_t(f.width));
    w.str("plumb_bob");
    w.sequence_length(5);  // no distortion: the model input is taken as a pinhole image
    for (int i = 0; i < 5; ++i) w.f64(0);
    for (double v : {double(k.fx), 0.0, double(k.cx), 0.0, double(k.fy), double(k.cy), 0.0, 0.0, 1.0}) w.f64(v);
    for (double v : {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}) w.f64(v);
    for (double v : {double(k.fx), 0.0, double(k.cx), 0.0, 0.0, double(k.fy), double(k.cy), 0.0, 0.0, 0.0, 1.0, 0.0})
      w.f64(v);
    w.u32(0);
    w.u32(0);
    for (int i = 0; i < 4; ++i) w.u32(0);  // roi: the whole image
    w.boolean(false);
    add(kCameraInfo, w);
  }
  const size_t n = size_t(f.height) * size_t(f.width);
  if (f.rgb.size() == 3 * n && n > 0) {
    cv::Mat rgb(f.height, f.width, CV_8UC3, const_cast<uint8_t*>(f.rgb.data())), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    std::vector<uint8_t> jpeg;
    if (!cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality}))
      throw std::runtime_error("frame " + std::to_string(f.index) + ": JPEG encoding failed");
    CdrWriter w;
    header(w, ns, camera);
    w.str("jpeg");
    w.byte_sequence(jpeg);
    add(kImage, w);
  }
  if (f.depth.size() == n && n > 0) {
    std::vector<float> depth = f.depth;  // masked pixels 0, as depth/dpt/ has them
    if (f.sky_mask.size() == n)
      for (size_t i = 0; i < n; ++i)
        if (f.sky_mask[i] == 0) depth[i] = 0;
    CdrWriter w;
    float_image(w, f, ns, camera, depth);
    add(kDepth, w);
  }
  if (f.depth_conf.size() == n && n > 0) {
    CdrWriter w;
    float_image(w, f, ns, camera, f.depth_conf);
    add(kConfidence, w);
  }
  if (f.depth.size() == n && n > 0 && options_.max_points > 0) {
    // The depth-unprojected points, chosen as points/dpt_unproj/ chooses them.
    const auto xyz = pose::unproject_depth_to_world(f.depth, f.height, f.width, f.camera_intrinsics(), f.w2c);
    const auto keep = select_points(options_.point_filter, f.depth_conf, f.sky_mask, n);
    std::vector<uint32_t> kept;
    for (size_t i = 0; i < n; ++i)
      if (keep[i]) kept.push_back(uint32_t(i));
    if (kept.size() > options_.max_points) {
      const auto idx = random::NumpyGenerator(uint64_t(f.index))
                           .choice_without_replacement(int64_t(kept.size()), int64_t(options_.max_points));
      std::vector<uint32_t> chosen;
      chosen.reserve(idx.size());
      for (int64_t i : idx) chosen.push_back(kept[size_t(i)]);
      kept.swap(chosen);
    }
    constexpr uint32_t kStep = 16;
    std::vector<uint8_t> data(kept.size() * kStep);
    bool dense = true;
    for (size_t j = 0; j < kept.size(); ++j) {
      const size_t i = kept[j];
      float v[4] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2], 0};
      dense = dense && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
      // PCL's packed colour: 0x00RRGGBB in a float32's bytes.
      const uint32_t rgb = f.rgb.size() == 3 * n
                               ? (uint32_t(f.rgb[3 * i]) << 16) | (uint32_t(f.rgb[3 * i + 1]) << 8) | f.rgb[3 * i + 2]
                               : 0xffffffu;
      std::memcpy(&v[3], &rgb, 4);
      std::memcpy(&data[j * kStep], v, kStep);
    }
    CdrWriter w;
    header(w, ns, world);
    w.u32(1);
    w.u32(uint32_t(kept.size()));
    w.sequence_length(4);
    const char* names[] = {"x", "y", "z", "rgb"};
    for (uint32_t c = 0; c < 4; ++c) {
      w.str(names[c]);
      w.u32(4 * c);
      w.u8(kFloat32);
      w.u32(1);
    }
    w.boolean(false);
    w.u32(kStep);
    w.u32(uint32_t(data.size()));
    w.byte_sequence(data);
    w.boolean(dense);
    add(kPoints, w);
  }
  return out;
}

RosMessage RosFrameMessages::path_message(uint64_t ns) const {
  CdrWriter w;
  header(w, ns, options_.world_frame);
  w.sequence_length(path_.size());
  for (const PathPose& p : path_) {
    header(w, p.stamp_ns, options_.world_frame);
    pose(w, p.position, p.orientation);
  }
  return {&topics_[kPath], ns, w.take()};
}

std::vector<RosMessage> RosFrameMessages::closing_messages() {
  std::vector<RosMessage> out;
  if (!path_sent_ && !path_.empty()) {
    out.push_back(path_message(path_.back().stamp_ns));
    last_path_ns_ = path_.back().stamp_ns;
    path_sent_ = true;
  }
  return out;
}

void RosFrameMessages::save(std::ostream& state) const {
  StateOut out(state);
  out.tag("ROSF");
  out.vec(path_);
  out.put<uint8_t>(path_sent_);
  out.put<uint8_t>(any_path_);
  out.put<uint64_t>(last_path_ns_);
}

void RosFrameMessages::restore(std::istream& state) {
  StateIn in(state);
  in.tag("ROSF");
  path_ = in.vec<PathPose>();
  path_sent_ = in.get<uint8_t>() != 0;
  any_path_ = in.get<uint8_t>() != 0;
  last_path_ns_ = in.get<uint64_t>();
}

}  // namespace longstream::io
