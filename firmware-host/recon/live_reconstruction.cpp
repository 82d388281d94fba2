// A frame waits (held, not copied) until the tracker has reported past its time, so the pose
// is interpolated, never extrapolated; a frame whose pose cannot come is released and counted.
#include "firmware-host/recon/live_reconstruction.h"

#include <chrono>
#include <cstdio>

#include "core/monotonic_clock.h"
#include "recon/calibration_chain.h"
#include "recon/changed_bricks.h"

namespace vista {
namespace {
constexpr int kBrick = 8;
constexpr int64_t kPoseWaitNs = 300'000'000;  // longer than any tracker's report interval
constexpr size_t kFillBricksPerStep = 16;     // about a millisecond of stick filling
}  // namespace

LiveReconstruction::LiveReconstruction(const UltrasoundSetup& setup, UltrasoundFrameSource& frames,
                                       const rt::PoseHistory& probe,
                                       const rt::PoseHistory* reference,
                                       std::function<void(const char*, bool)> hook, bool quiet)
    : setup_(setup),
      frames_(frames),
      probe_(probe),
      reference_(reference),
      hook_(std::move(hook)),
      quiet_(quiet),
      patient_grid_(setup.patient_grid()),
      volume_(setup.grid, setup.interpolation, setup.compounding) {
  if (!setup.hole_filling.empty()) filler_.emplace(setup.grid, setup.hole_filling);
  const std::vector<float> zeros(size_t(setup.grid.voxel_count()), 0.0f);
  for (int k = 0; k < 3; ++k) buffers_.slot(k).volume = RenderVolume(patient_grid_, zeros);
  const glm::ivec3 nb = volume_.bricks();
  changed_at_.assign(size_t(nb.x) * size_t(nb.y) * size_t(nb.z), 0);
  copy_.reserve(changed_at_.size());
  if (setup.sequence) {
    mask_ = recon::FrameMask(setup.sequence->width, setup.sequence->height, setup.clip, setup.fan);
    flip_ = recon::mf_from_stored(setup.sequence->image_orientation, setup.sequence->width,
                                  setup.sequence->height);
  }
}

LiveReconstruction::~LiveReconstruction() {
  stop();
}

void LiveReconstruction::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void LiveReconstruction::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

const UltrasoundGeneration* LiveReconstruction::latest() {
  if (buffers_.acquire()) have_front_ = true;
  return have_front_ ? &buffers_.front() : nullptr;
}

// The tracker has reported past the frame's time (plus the offset), so its pose interpolates.
int64_t LiveReconstruction::pose_time(const UltrasoundFrame& f) const {
  return f.t_ns + int64_t(setup_.description.temporal_offset_ms * 1e6);
}

bool LiveReconstruction::pose_due(const UltrasoundFrame& f) const {
  if (f.has_pose) return true;
  const int64_t t = pose_time(f);
  rt::PoseSample newest;
  return probe_.latest(&newest) && newest.t_ns >= t &&
         (!reference_ || (reference_->latest(&newest) && newest.t_ns >= t));
}

bool LiveReconstruction::paste(const UltrasoundFrame& f) {
  if (!f.grey8 || (mask_.width() && (mask_.width() != f.width || mask_.height() != f.height))) {
    stats_.wrong_format.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  glm::dmat4 T_reference_pixel = f.T_reference_pixel;
  if (!f.has_pose) {
    const int64_t t = pose_time(f);
    Pose probe, reference;
    const rt::PoseLookup pr = probe_.at(t, &probe);
    const rt::PoseLookup rr = reference_ ? reference_->at(t, &reference) : rt::PoseLookup::ok;
    for (const rt::PoseLookup r : {pr, rr}) {
      if (r == rt::PoseLookup::ok) continue;
      auto& counter = r == rt::PoseLookup::gap       ? stats_.pose_gap
                      : r == rt::PoseLookup::invalid ? stats_.pose_invalid
                                                     : stats_.no_pose;
      counter.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    const glm::dmat4 T_reference_tracker =
        reference_ ? glm::inverse(matrix_from_pose(reference)) : glm::dmat4(1.0);
    T_reference_pixel =
        T_reference_tracker * matrix_from_pose(probe) * setup_.image_to_probe * flip_;
  }
  const uint64_t before = volume_.generation();
  volume_.paste(f.pixels.data(), f.bytes_per_line, mask_, T_reference_pixel);
  volume_.end_frame();
  if (filler_) filler_->queue_changed(volume_, before);
  stats_.pasted.fetch_add(1, std::memory_order_relaxed);
  newest_T_ = setup_.description.T_patient_reference * T_reference_pixel;
  newest_size_ = {f.width, f.height};
  newest_ns_ = f.t_ns;
  if (oldest_unpublished_ns_ == 0) oldest_unpublished_ns_ = f.t_ns;
  return true;
}

void LiveReconstruction::publish(int64_t now_ns) {
  ++publication_;
  // Bricks holding a pasted voxel, and their neighbours (a trilinear splat reaches one voxel
  // into the next brick, and a brick reads its neighbour's first voxel layer).
  recon::for_bricks_near_changed(volume_.brick_stamps(), volume_.bricks(), published_generation_, 1,
                                 [this](size_t b) { changed_at_[b] = publication_; });
  published_generation_ = volume_.generation();
  filled_since_publish_ = false;
  UltrasoundGeneration& back = buffers_.back();
  copy_.clear();
  for (size_t b = 0; b < changed_at_.size(); ++b)
    if (changed_at_[b] > back.publication) copy_.push_back(uint32_t(b));
  back.volume.write_bricks(copy_, volume_.values());
  back.publication = publication_;
  back.frames = stats_.pasted.load(std::memory_order_relaxed);
  back.T_patient_pixel = newest_T_;
  back.frame_size = newest_size_;
  back.frame_ns = newest_ns_;
  buffers_.publish();
  stats_.publications.fetch_add(1, std::memory_order_relaxed);
  stats_.bricks_copied.fetch_add(copy_.size(), std::memory_order_relaxed);
  if (oldest_unpublished_ns_ > 0)
    stats_.last_frame_to_publication_ns.store(now_ns - oldest_unpublished_ns_,
                                              std::memory_order_relaxed);
  oldest_unpublished_ns_ = 0;
}

void LiveReconstruction::run() {
  const int64_t period = int64_t(1e9 / setup_.description.publish_hz);
  int64_t last_publish = 0;
  bool holding = false, steady = false;
  UltrasoundFrame f;
  while (running_.load(std::memory_order_acquire)) {
    bool worked = false;
    if (!holding && frames_.next(&f)) {
      holding = true;
      // Not idle from before the frame is counted, so whoever sees the count sees it busy.
      idle_.store(false, std::memory_order_seq_cst);
      stats_.frames.fetch_add(1, std::memory_order_seq_cst);
      if (!mask_.width()) {
        // A live grabber's frame size is known only now: the one allocation after start-up,
        // before the thread declares itself steady.
        if (f.grey8) mask_ = recon::FrameMask(f.width, f.height, setup_.clip, setup_.fan);
      }
    }
    if (holding) {
      // The tracker has not reported past the frame yet: hold it a little, then give up.
      const bool due = pose_due(f);
      if (due || monotonic_ns() - f.t_ns > kPoseWaitNs) {
        if (due) {
          paste(f);
        } else {
          stats_.no_pose.fetch_add(1, std::memory_order_relaxed);
        }
        frames_.release(f);
        holding = false;
        worked = true;
      }
    }
    if (!worked && filler_ && filler_->queued()) {
      // Holes around what changed, a few bricks at a time so the next frame is not kept
      // waiting; they reach the renderer with the next generation.
      filler_->fill_queued(volume_, kFillBricksPerStep);
      for (const uint32_t b : filler_->refilled_bricks()) changed_at_[b] = publication_ + 1;
      filled_since_publish_ = true;
      worked = true;
    }
    const int64_t now = monotonic_ns();
    if ((volume_.generation() > published_generation_ || filled_since_publish_) &&
        now - last_publish >= period) {
      publish(now);
      last_publish = now;
      worked = true;
      if (!steady && hook_) {
        hook_("reconstruction", true);
        steady = true;
      }
    }
    idle_.store(!holding && !worked && !(filler_ && filler_->queued()) &&
                    volume_.generation() == published_generation_ && !filled_since_publish_,
                std::memory_order_seq_cst);
    if (!worked) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (holding) frames_.release(f);
  if (steady && hook_) hook_("reconstruction", false);
}

}  // namespace vista
