#include "drone_app/platform/companion/companion_params.hpp"

namespace alight::drone_app::companion {

const common::ParamTable<CompanionConfig>& companion_param_table() {
  static const auto table = [] {
    using C = CompanionConfig;
    using F = v4l2::PixelFormat;
    const C d;
    common::ParamTable<C> t("companion");
    t.add("camera_device", &C::camera_device, d.camera_device, "",
          "the downward camera (V4L2); /dev/v4l/by-id/... keeps it when USB devices are renumbered")
        .add("camera_width", &C::camera_width, d.camera_width, "px",
             "the image width asked of the driver", {16, 4096})
        .add("camera_height", &C::camera_height, d.camera_height, "px",
             "the image height asked of the driver", {16, 4096})
        .add_choice("camera_format", &C::camera_format, d.camera_format,
                    {{"uyvy", F::kUyvy},
                     {"yuyv", F::kYuyv},
                     {"yvyu", F::kYvyu},
                     {"vyuy", F::kVyuy},
                     {"grey", F::kGrey},
                     {"nv12", F::kNv12},
                     {"nv21", F::kNv21},
                     {"yu12", F::kYu12},
                     {"yv12", F::kYv12},
                     {"mjpeg", F::kMjpeg}},
                    "the pixel format asked of the driver (v4l2-ctl --list-formats-ext lists what "
                    "it offers); each is sent on as grey levels")
        .add("camera_fps", &C::camera_fps, d.camera_fps, "Hz",
             "the frame rate asked of the driver; 0: its own", {0.0, 240.0})
        .add_choice("pose", &C::pose, d.pose,
                    {{"autopilot", PoseInput::kAutopilot}, {"mocap", PoseInput::kMocap}},
                    "the drone's pose with each image: the autopilot's estimate over the mavlink "
                    "section's link, or the mocap section's VRPN body")
        .add("camera_position_m", &C::camera_position_m, d.camera_position_m, "m",
             "the camera's centre in the body frame [x forward, y right, z down], as ArduPilot's "
             "PLND_CAM_POS",
             {-2.0, 2.0});
    t.require(
        "camera_width", [](const C& c) { return c.camera_width % 2 == 0; },
        "even: the 4:2:2 and 4:2:0 formats carry their pixels in pairs");
    t.require(
        "camera_position_m", [](const C& c) { return c.camera_position_m.size() == 3; },
        "[x, y, z] in metres");
    return t;
  }();
  return table;
}

v4l2::V4l2CameraParams camera_params(const CompanionConfig& c) {
  v4l2::V4l2CameraParams p;
  p.device = c.camera_device;
  p.width = c.camera_width;
  p.height = c.camera_height;
  p.format = c.camera_format;
  p.fps = c.camera_fps;
  return p;
}

}  // namespace alight::drone_app::companion
