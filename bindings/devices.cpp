// Python bindings of cpp/src/devices: the one device API (open, list, start, read), frames as numpy views of
// the driver's buffers, and the portable directory recorder.
#include <pybind11/stl.h>

#include <cmath>
#include <memory>

#include "arrays.h"
#include "modules.h"
#include "stereorig/core/error.h"
#include "stereorig/devices/device.h"
#include "stereorig/devices/recording.h"
#include "stereorig/devices/recording_index.h"

namespace py = pybind11;

namespace stereorig::py_bindings {
namespace {

// Seconds a Python iteration waits for the next frame set before it raises DeviceError.
constexpr double kIterationTimeout = 5.0;

// The frame's pixels as a read-only numpy array over the same memory. The array holds a reference to the
// driver buffer (through the shared_ptr), so it stays valid after the frame, the device or the stream is gone.
py::array FrameData(const Frame& f) {
  if (!f.data) throw DeviceError("frame has no pixels");
  py::dtype dt = py::dtype::of<std::uint8_t>();
  std::vector<py::ssize_t> shape{f.height, f.width};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(f.stride)};
  switch (f.format) {
    case PixelFormat::kDepth1mm:
    case PixelFormat::kDepth100um:
    case PixelFormat::kDepthRaw11:
    case PixelFormat::kGray16:
      dt = py::dtype::of<std::uint16_t>();
      strides.push_back(2);
      break;
    case PixelFormat::kRgb888:
      shape.push_back(3);
      strides.push_back(3);
      strides.push_back(1);
      break;
    case PixelFormat::kYuv422:
    case PixelFormat::kYuyv:
      shape.push_back(2);
      strides.push_back(2);
      strides.push_back(1);
      break;
    case PixelFormat::kJpeg:
      shape = {static_cast<py::ssize_t>(f.stride)};
      strides = {1};
      break;
    default: strides.push_back(1); break;
  }
  auto* owner = new std::shared_ptr<const std::uint8_t>(f.data);
  py::capsule base(owner, [](void* p) { delete static_cast<std::shared_ptr<const std::uint8_t>*>(p); });
  py::array a(dt, shape, strides, f.data.get(), base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// A mode request from None, a VideoMode, a (width, height[, fps[, format]]) tuple, or a dict with those keys.
ModeRequest AsModeRequest(py::handle obj, const std::string& stream) {
  ModeRequest r;
  if (obj.is_none()) return r;
  if (py::isinstance<VideoMode>(obj)) {
    const VideoMode m = obj.cast<VideoMode>();
    r.width = m.width, r.height = m.height, r.fps = m.fps, r.format = m.format;
    return r;
  }
  const std::string name = "modes['" + stream + "']";
  auto as_int = [&](py::handle v, const char* what) {
    if (!py::isinstance<py::int_>(v)) throw py::type_error(name + ": " + what + " must be an int");
    const long long x = v.cast<long long>();
    if (x <= 0 || x > 65535) throw py::value_error(name + ": " + what + " must be in 1..65535");
    return static_cast<int>(x);
  };
  auto as_fps = [&](py::handle v) {
    const double x = v.cast<double>();
    if (!(x > 0) || !std::isfinite(x)) throw py::value_error(name + ": fps must be positive");
    return x;
  };
  if (py::isinstance<py::dict>(obj)) {
    py::dict d = py::reinterpret_borrow<py::dict>(obj);
    for (auto item : d) {
      const std::string key = py::str(item.first);
      if (key == "width")
        r.width = as_int(item.second, "width");
      else if (key == "height")
        r.height = as_int(item.second, "height");
      else if (key == "fps")
        r.fps = as_fps(item.second);
      else if (key == "format")
        r.format = PixelFormatFromName(py::str(item.second));
      else
        throw py::value_error(name + ": unknown key '" + key + "' (expected width, height, fps, format)");
    }
    return r;
  }
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj))
    throw py::type_error(name + ": expected None, a VideoMode, (width, height[, fps[, format]]) or a dict");
  py::sequence s = py::reinterpret_borrow<py::sequence>(obj);
  if (s.size() < 2 || s.size() > 4) throw py::value_error(name + ": expected (width, height[, fps[, format]])");
  r.width = as_int(s[0], "width");
  r.height = as_int(s[1], "height");
  if (s.size() > 2 && !s[2].is_none()) r.fps = as_fps(s[2]);
  if (s.size() > 3 && !s[3].is_none()) r.format = PixelFormatFromName(py::str(s[3]));
  return r;
}

// {'depth': StreamInfo, ...} in the device's order of streams.
std::map<std::string, StreamInfo> StreamsByName(const DeviceInfo& d) {
  std::map<std::string, StreamInfo> out;
  for (const StreamInfo& s : d.streams) out[StreamName(s.type)] = s;
  return out;
}

// Python numbers (numpy's too) as seconds or counts; anything else, or out of range, is a TypeError or
// ValueError naming the argument (pybind11 would list every overload instead).
double Seconds(py::handle value, const char* name) {
  if (PyBool_Check(value.ptr()) ||
      !(PyFloat_Check(value.ptr()) || PyIndex_Check(value.ptr()) || py::hasattr(value, "__float__")) ||
      py::isinstance<py::str>(value))
    throw py::type_error(std::string(name) + ": expected a number of seconds, got " +
                         std::string(py::str(py::type::of(value).attr("__name__"))));
  return py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
}

long long Count(py::handle value, const char* name, long long lo, long long hi) {
  if (PyBool_Check(value.ptr()) || !PyIndex_Check(value.ptr()))
    throw py::type_error(std::string(name) + ": expected an integer, got " +
                         std::string(py::str(py::type::of(value).attr("__name__"))));
  const py::int_ number = py::reinterpret_steal<py::int_>(PyNumber_Index(value.ptr()));
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(number.ptr(), &overflow);
  if (overflow != 0 || v < lo || v > hi)
    throw py::value_error(std::string(name) + ": expected " + std::to_string(lo) + " to " + std::to_string(hi) +
                          ", got " + std::string(py::str(number)));
  return v;
}

std::optional<FrameSet> ReadWithoutGil(const std::shared_ptr<Device>& device, double timeout) {
  py::gil_scoped_release release;
  return device->Read(timeout);
}

std::string ModeRepr(const VideoMode& m) { return "VideoMode(" + ToString(m) + ")"; }

}  // namespace

void init_devices(py::module_& m) {
  py::class_<VideoMode>(m, "VideoMode", "A stream mode: size, frame rate and pixel format.")
      .def(py::init([](int width, int height, double fps, const std::string& format) {
             return VideoMode{width, height, fps, PixelFormatFromName(format)};
           }),
           py::arg("width"), py::arg("height"), py::arg("fps"), py::arg("format"))
      .def_readonly("width", &VideoMode::width)
      .def_readonly("height", &VideoMode::height)
      .def_readonly("fps", &VideoMode::fps)
      .def_property_readonly("format", [](const VideoMode& v) { return PixelFormatName(v.format); })
      .def_property_readonly("size", [](const VideoMode& v) { return py::make_tuple(v.width, v.height); })
      .def(
          "__eq__",
          [](const VideoMode& a, const py::object& other) -> py::object {
            if (!py::isinstance<VideoMode>(other)) return py::reinterpret_borrow<py::object>(Py_NotImplemented);
            return py::bool_(a == other.cast<VideoMode>());
          },
          py::arg("other"))
      .def("__hash__", [](const VideoMode& v) { return py::hash(py::str(ToString(v))); })
      .def("__repr__", &ModeRepr);

  py::class_<StreamInfo>(m, "StreamInfo", "One stream of a device and the modes it offers.")
      .def_property_readonly("type", [](const StreamInfo& s) { return StreamName(s.type); })
      .def_readonly("modes", &StreamInfo::modes)
      .def_readonly("default_mode", &StreamInfo::default_mode)
      .def("__repr__", [](const StreamInfo& s) {
        return std::string("StreamInfo(") + StreamName(s.type) + ", " + std::to_string(s.modes.size()) +
               " modes, default " + ToString(s.default_mode) + ")";
      });

  py::class_<DeviceInfo>(m, "DeviceInfo", "A device as list_devices() finds it.")
      .def_readonly("uri", &DeviceInfo::uri)
      .def_readonly("backend", &DeviceInfo::backend)
      .def_readonly("name", &DeviceInfo::name)
      .def_readonly("vendor", &DeviceInfo::vendor)
      .def_readonly("serial", &DeviceInfo::serial)
      .def_readonly("warnings", &DeviceInfo::warnings,
                    "What opening found and worked around (a recording cut short, ...); stereorig.open warns.")
      .def_property_readonly("streams", &StreamsByName,
                             "{'depth': StreamInfo, 'color': ..., 'ir': ...} for the streams the device has.")
      .def("__repr__", [](const DeviceInfo& d) { return "DeviceInfo('" + d.uri + "', '" + d.name + "')"; });

  py::class_<Frame>(m, "Frame", "One image of one stream, with the device's and the host's timestamps.")
      .def_property_readonly("stream", [](const Frame& f) { return StreamName(f.stream); })
      .def_property_readonly("format", [](const Frame& f) { return PixelFormatName(f.format); })
      .def_readonly("width", &Frame::width)
      .def_readonly("height", &Frame::height)
      .def_property_readonly("data", &FrameData,
                             "The pixels as a read-only numpy array over the driver's buffer (no copy; the array "
                             "keeps the buffer alive). depth: uint16 (H, W) in mm (format depth_1mm) or 100 um; "
                             "color: uint8 (H, W, 3) RGB; ir: uint16 or uint8 (H, W). Use .copy() to modify.")
      .def_readonly("timestamp", &Frame::timestamp, "Device clock in seconds.")
      .def_readonly("host_time", &Frame::host_time,
                    "Host monotonic clock (time.monotonic()) in seconds when the frame arrived.")
      .def_readonly("index", &Frame::index, "The driver's frame number.")
      .def_readonly("sensor", &Frame::sensor, "Which camera of a multi-camera device (stereo rig: 0 left, 1 right).")
      .def_property_readonly(
          "depth_scale",
          [](const Frame& f) -> py::object {
            if (f.format == PixelFormat::kDepth1mm) return py::float_(0.001);
            if (f.format == PixelFormat::kDepth100um) return py::float_(0.0001);
            return py::none();
          },
          "Metres per depth unit (0.001 or 0.0001); None for non-metric frames.")
      .def("__repr__", [](const Frame& f) {
        return std::string("Frame(") + StreamName(f.stream) + ", " + std::to_string(f.width) + "x" +
               std::to_string(f.height) + " " + PixelFormatName(f.format) + ", index " + std::to_string(f.index) +
               ", t=" + std::to_string(f.timestamp) + ")";
      });

  py::class_<FrameSet>(m, "FrameSet", "The frames of one instant, one per started stream.")
      .def_readonly("index", &FrameSet::index, "Counts frame sets since start(); a gap means sets were dropped.")
      .def_readonly("frames", &FrameSet::frames)
      .def_property_readonly("depth",
                             [](const FrameSet& s) -> py::object {
                               const Frame* f = s.Find(StreamType::kDepth);
                               return f ? py::cast(*f) : py::none();
                             })
      .def_property_readonly("color",
                             [](const FrameSet& s) -> py::object {
                               const Frame* f = s.Find(StreamType::kColor);
                               return f ? py::cast(*f) : py::none();
                             })
      .def_property_readonly("ir",
                             [](const FrameSet& s) -> py::object {
                               const Frame* f = s.Find(StreamType::kIr);
                               return f ? py::cast(*f) : py::none();
                             })
      .def_property_readonly(
          "left",
          [](const FrameSet& s) -> py::object {
            for (const Frame& f : s.frames)
              if (f.sensor == 0 && f.stream != StreamType::kDepth) return py::cast(f);
            return py::none();
          },
          "Stereo rig: the left camera's image (colour, else IR); None for other devices' sets without one.")
      .def_property_readonly(
          "right",
          [](const FrameSet& s) -> py::object {
            for (const Frame& f : s.frames)
              if (f.sensor == 1 && f.stream != StreamType::kDepth) return py::cast(f);
            return py::none();
          },
          "Stereo rig: the right camera's image (colour, else IR); None unless the set comes from a rig.")
      .def_readonly("skew", &FrameSet::skew, "Stereo rig: right minus left timestamp of the pair, seconds.")
      .def("__getitem__",
           [](const FrameSet& s, const std::string& name) {
             const Frame* f = s.Find(StreamFromName(name));
             if (!f) throw py::key_error("no '" + name + "' frame in this set");
             return *f;
           })
      .def("__contains__",
           [](const FrameSet& s, const std::string& name) { return s.Find(StreamFromName(name)) != nullptr; })
      .def("__len__", [](const FrameSet& s) { return s.frames.size(); })
      .def(
          "__iter__", [](const FrameSet& s) { return py::make_iterator(s.frames.begin(), s.frames.end()); },
          py::keep_alive<0, 1>())
      .def("__repr__", [](const FrameSet& s) {
        std::string names;
        for (const Frame& f : s.frames) names += (names.empty() ? "" : ", ") + std::string(StreamName(f.stream));
        return "FrameSet(" + std::to_string(s.index) + ": " + names + ")";
      });

  py::class_<ControlInfo>(m, "ControlInfo", "A device setting with its range.")
      .def_readonly("name", &ControlInfo::name)
      .def_readonly("minimum", &ControlInfo::minimum)
      .def_readonly("maximum", &ControlInfo::maximum)
      .def_readonly("step", &ControlInfo::step)
      .def_readonly("default", &ControlInfo::default_value)
      .def_readonly("read_only", &ControlInfo::read_only)
      .def_readonly("description", &ControlInfo::description)
      .def("__repr__", [](const ControlInfo& c) {
        return "ControlInfo('" + c.name + "', " + std::to_string(c.minimum) + ".." + std::to_string(c.maximum) +
               (c.read_only ? ", read-only)" : ")");
      });

  py::class_<DeviceStats>(m, "DeviceStats", "Frame-set counters since start().")
      .def_readonly("frame_sets", &DeviceStats::frame_sets)
      .def_readonly("dropped", &DeviceStats::dropped, "Sets lost because the read queue was full.")
      .def_readonly("skipped", &DeviceStats::skipped, "Sets discarded on purpose by latest mode.")
      .def_readonly("unpaired", &DeviceStats::unpaired,
                    "Frames replaced by a newer frame of their stream before the other streams caught up.")
      .def("__repr__", [](const DeviceStats& s) {
        return "DeviceStats(frame_sets=" + std::to_string(s.frame_sets) + ", dropped=" + std::to_string(s.dropped) +
               ", skipped=" + std::to_string(s.skipped) + ", unpaired=" + std::to_string(s.unpaired) + ")";
      });

  py::class_<BackendInfo>(m, "BackendInfo", "A device backend and whether this build has it.")
      .def_readonly("scheme", &BackendInfo::scheme)
      .def_readonly("available", &BackendInfo::available)
      .def_readonly("detail", &BackendInfo::detail)
      .def("__repr__", [](const BackendInfo& b) {
        return "BackendInfo('" + b.scheme + "', available=" + (b.available ? "True" : "False") + ")";
      });

  py::class_<Device, std::shared_ptr<Device>>(m, "Device",
                                              "An open camera. Use as a context manager; iterate for frame sets.")
      .def_property_readonly("info", &Device::Info, py::return_value_policy::copy)
      .def_property_readonly("uri", [](const Device& d) { return d.Info().uri; })
      .def_property_readonly(
          "streams", [](const Device& d) { return StreamsByName(d.Info()); },
          "{'depth': StreamInfo, ...}: each stream with its modes.")
      .def(
          "start",
          [](Device& d, py::object streams, py::object modes, bool registration, bool sync, bool mirror, bool latest,
             py::handle queue_size) {
            StartOptions o;
            o.registration = registration, o.sync = sync, o.mirror = mirror, o.latest = latest;
            o.queue_size = static_cast<std::size_t>(Count(queue_size, "queue_size", 1, 100000));
            py::dict mode_dict;
            if (!modes.is_none()) {
              if (!py::isinstance<py::dict>(modes)) throw py::type_error("modes: expected a dict {stream: mode}");
              mode_dict = py::reinterpret_borrow<py::dict>(modes);
            }
            if (!streams.is_none()) {
              if (py::isinstance<py::str>(streams))
                throw py::type_error("streams: expected a list of names such as ['depth', 'color']");
              for (py::handle s : streams) o.streams[StreamFromName(py::str(s))] = ModeRequest{};
            }
            for (auto item : mode_dict) {
              const std::string name = py::str(item.first);
              const StreamType type = StreamFromName(name);
              if (!streams.is_none() && !o.streams.count(type))
                throw py::value_error("modes: '" + name + "' is not in streams");
              o.streams[type] = AsModeRequest(item.second, name);
            }
            py::gil_scoped_release release;
            d.Start(o);
          },
          py::arg("streams") = py::none(), py::kw_only(), py::arg("modes") = py::none(),
          py::arg("registration") = false, py::arg("sync") = false, py::arg("mirror") = false,
          py::arg("latest") = false, py::arg("queue_size") = 16,
          "Starts streaming. streams: names (default: every stream of the device); modes: {name: VideoMode | "
          "(width, height[, fps[, format]]) | dict}; registration: depth warped to colour; sync: hardware frame "
          "sync; mirror: flip left-right; latest: read() returns the newest set and discards older ones; "
          "queue_size: sets kept in queue mode before the oldest is dropped (counted in stats).")
      .def("stop",
           [](Device& d) {
             py::gil_scoped_release release;
             d.Stop();
           })
      .def_property_readonly("is_streaming", &Device::IsStreaming)
      .def_property_readonly("active_modes",
                             [](const Device& d) {
                               std::map<std::string, VideoMode> out;
                               for (const auto& [type, mode] : d.ActiveModes()) out[StreamName(type)] = mode;
                               return out;
                             })
      .def(
          "read",
          [](const std::shared_ptr<Device>& d, py::handle timeout) -> py::object {
            std::optional<FrameSet> set = ReadWithoutGil(d, Seconds(timeout, "timeout"));
            if (!set) return py::none();
            return py::cast(std::move(*set));
          },
          py::arg("timeout") = 1.0,
          "The next frame set (waits without the GIL). Raises DeviceError after `timeout` seconds or if the "
          "device failed; returns None at the end of a recording that does not loop.")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__",
           [](const std::shared_ptr<Device>& d) {
             std::optional<FrameSet> set = ReadWithoutGil(d, kIterationTimeout);
             if (!set) throw py::stop_iteration();
             return std::move(*set);
           })
      .def_property_readonly("stats", &Device::Stats)
      .def(
          "intrinsics", [](const Device& d, const std::string& stream) { return d.Intrinsics(StreamFromName(stream)); },
          py::arg("stream"),
          "The stream's CameraModel in its active (or default) mode: the device's calibration if it has one, "
          "else a pinhole from the sensor's fields of view.")
      .def("controls", &Device::Controls)
      .def("get_control", &Device::GetControl, py::arg("name"))
      .def(
          "set_control",
          [](Device& d, const std::string& name, double value) {
            py::gil_scoped_release release;
            d.SetControl(name, value);
          },
          py::arg("name"), py::arg("value"))
      .def(
          "start_recording",
          [](Device& d, const std::string& path) {
            py::gil_scoped_release release;
            d.StartRecording(path);
          },
          py::arg("path"), "Native recording of the started streams (OpenNI2: an .oni file).")
      .def("stop_recording",
           [](Device& d) {
             py::gil_scoped_release release;
             d.StopRecording();
           })
      .def("close",
           [](Device& d) {
             py::gil_scoped_release release;
             d.Close();
           })
      .def("__enter__", [](py::object self) { return self; })
      .def(
          "__exit__",
          [](Device& d, const py::object&, const py::object&, const py::object&) {
            py::gil_scoped_release release;
            d.Close();
          },
          py::arg("exc_type"), py::arg("exc"), py::arg("traceback"))
      .def("__repr__", [](const Device& d) {
        return "Device('" + d.Info().uri + "', " + (d.IsStreaming() ? "streaming" : "stopped") + ")";
      });

  m.def(
      "_list_devices",
      [] {
        py::gil_scoped_release release;
        return ListDevices();
      },
      "Every device of every compiled backend that is present now.");
  m.def(
      "_open_device",
      [](const std::string& uri, const DeviceOptions& options) {
        py::gil_scoped_release release;
        return std::shared_ptr<Device>(OpenDevice(uri, options));
      },
      py::arg("uri"), py::arg("options"), "OpenDevice with string options (stereorig.open converts them).");
  m.def("device_backends", &Backends, "The device backends this build knows and whether each is available.");

  py::class_<DirectoryRecorder>(m, "DirectoryRecorder",
                                "Writes frame sets as 16-bit / RGB PNGs plus frames.csv (the portable format).")
      .def(py::init<const std::string&, bool, std::size_t>(), py::arg("directory"), py::arg("overwrite") = false,
           py::arg("max_pending") = 64)
      .def(
          "set_intrinsics",
          [](DirectoryRecorder& r, const std::string& stream, const CameraModel& cam) {
            r.SetIntrinsics(StreamFromName(stream), cam);
          },
          py::arg("stream"), py::arg("camera"))
      .def(
          "write",
          [](DirectoryRecorder& r, const FrameSet& set) {
            py::gil_scoped_release release;
            r.Write(set);
          },
          py::arg("frames"), "Queues a frame set; PNG encoding runs on a background thread (no pixel copy).")
      .def("close",
           [](DirectoryRecorder& r) {
             py::gil_scoped_release release;
             r.Close();
           })
      .def_property_readonly("sets_written", &DirectoryRecorder::sets_written)
      .def_property_readonly("directory", &DirectoryRecorder::directory)
      .def("__enter__", [](py::object self) { return self; })
      .def(
          "__exit__",
          [](DirectoryRecorder& r, const py::object&, const py::object&, const py::object&) {
            py::gil_scoped_release release;
            r.Close();
          },
          py::arg("exc_type"), py::arg("exc"), py::arg("traceback"));

  m.def(
      "read_recording_index",
      [](const std::string& directory) {
        RecordingIndex index;
        {
          py::gil_scoped_release release;
          index = ReadRecordingIndex(directory);
        }
        py::list rows;
        for (const RecordedSet& set : index.sets)
          for (const RecordedFrame& f : set.frames) {
            const std::string stream =
                std::string(StreamName(f.stream)) + (f.sensor ? "_" + std::to_string(f.sensor) : "");
            rows.append(py::make_tuple(set.number, stream, f.index, f.timestamp, f.host_time, f.file));
          }
        return py::make_tuple(rows, index.warning);
      },
      py::arg("directory"),
      "A recording's frames.csv, checked as playback checks it: ([(set, stream, index, timestamp, host_time, "
      "file)], warning). file is directory joined with the recorded path; warning is non-empty when a cut last line "
      "was dropped.");
}

}  // namespace stereorig::py_bindings
