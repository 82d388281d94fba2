// The device threads' per-sample cost: decoding a report of each class, one fusion step, a pose
// history push and an interpolated lookup, and a V4L2 frame through capture and grey
// conversion on the fake device. A 1 kHz IMU leaves 1 ms per report; these should be far below.
#include <benchmark/benchmark.h>
#include <linux/videodev2.h>

#include "core/rt/pose_history.h"
#include "drivers/hid/axis_device.h"
#include "drivers/hid/imu_fusion.h"
#include "drivers/hid/imu_tracker_packet.h"
#include "drivers/hid/pose_tracker_report.h"
#include "drivers/v4l2/v4l2_capture.h"
#include "mocks/fake_v4l2_device.h"
#include "mocks/reference_descriptors.h"

namespace {
using namespace vista;

void BM_DescriptorParse(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(hid::parse_report_descriptor(mocks::extreme_3d_pro_descriptor()));
}
BENCHMARK(BM_DescriptorParse);

void BM_JoystickReport(benchmark::State& state) {
  const hid::AxisDevice dev(hid::parse_report_descriptor(mocks::extreme_3d_pro_descriptor()));
  uint8_t r[7] = {1, 2, 3, 4, 5, 6, 7};
  hid::AxisState s;
  for (auto _ : state) {
    ++r[0];
    benchmark::DoNotOptimize(dev.decode(r, 0, &s));
  }
}
BENCHMARK(BM_JoystickReport);

void BM_PoseReport(benchmark::State& state) {
  const hid::PoseTrackerDecoder dec(
      hid::parse_report_descriptor(hid::pose_tracker_report_descriptor()));
  hid::PoseReport in;
  in.pose.orientation = glm::normalize(glm::dquat(1, 0.1, 0.2, 0.3));
  uint8_t buf[32];
  const size_t n = dec.encode(in, true, buf);
  hid::PoseReport out;
  for (auto _ : state) benchmark::DoNotOptimize(dec.decode(std::span(buf, n), &out));
}
BENCHMARK(BM_PoseReport);

void BM_ImuReportAndFusion(benchmark::State& state) {
  hid::ImuSensorReport in;
  in.sample_count = 3;
  for (auto& s : in.samples) s.gyro = {0.1, 0.2, 0.3}, s.accel = {0, 9.8, 0};
  uint8_t buf[hid::kImuSensorReportSize];
  hid::encode_imu_sensor_report(in, buf);
  hid::ImuFusion f;
  for (auto _ : state) {
    hid::ImuSensorReport r;
    hid::decode_imu_sensor_report(buf, &r);
    for (int k = 0; k < r.valid_samples(); ++k)
      f.update(0.001, r.samples[k].gyro, r.samples[k].accel);
    benchmark::DoNotOptimize(f.orientation());
  }
}
BENCHMARK(BM_ImuReportAndFusion);

void BM_PoseHistoryPushAndLookup(benchmark::State& state) {
  rt::PoseHistory h(1024);
  int64_t t = 0;
  for (int k = 0; k < 1024; ++k) h.push({t += 1'000'000, {}, true});
  Pose p;
  for (auto _ : state) {
    h.push({t += 1'000'000,
            {glm::dvec3(1, 2, 3), glm::angleAxis(double(t) * 1e-9, glm::dvec3(0, 0, 1))},
            true});
    benchmark::DoNotOptimize(h.at(t - 500'500'000, &p));
  }
}
BENCHMARK(BM_PoseHistoryPushAndLookup);

void BM_V4l2FrameToGrey(benchmark::State& state) {
  PlusSequence seq;
  seq.width = 820;
  seq.height = 616;
  seq.frames.resize(4);
  for (size_t k = 0; k < 4; ++k) seq.frames[k].timestamp_s = 0.05 * double(k);
  seq.pixels.assign(4 * 820 * 616, 100);
  mocks::FakeV4l2Device dev(seq, "/dev/video7", mocks::Pacing::fastest, 0);
  dev.set_loop(true);
  v4l2::V4l2Capture cap(dev, "/dev/video7", {0, 0, {uint32_t(state.range(0))}, 4});
  std::vector<uint8_t> grey(820 * 616);
  for (auto _ : state) {
    const v4l2::CapturedFrame f = cap.next(0);
    cap.to_grey(f, grey);
    cap.release(f);
  }
  state.SetLabel(v4l2::fourcc_name(uint32_t(state.range(0))) +
                 " 820x616 (includes the fake's frame fill)");
}
BENCHMARK(BM_V4l2FrameToGrey)->Arg(V4L2_PIX_FMT_GREY)->Arg(V4L2_PIX_FMT_YUYV);

}  // namespace

BENCHMARK_MAIN();
