// A real SDL window under Xvfb (started here when no display is set): what the X server holds
// for the session's window, read back with XGetImage, is exactly the frame the session
// rendered for it.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "drivers/display/window.h"
#include "tests/support/session_fixture.h"
#include "tests/support/x11_display.h"

namespace vista {
namespace {

TEST(WindowScreenshot, TheXServerShowsExactlyTheRenderedFrame) {
  test::VirtualDisplay display;
  if (!display.ok()) GTEST_SKIP() << display.why();
  auto scene = test::load_session_scene();
  auto engine = test::start_engine(*scene);
  SessionOptions o = test::small_session(*engine, 200, 120);
  o.view.stereo = SessionDescription::Stereo::side_by_side;
  o.max_frames = 40;
  o.panel = false;  // the frame alone; the panel has its own test
  const char* title = "Vista screenshot test";
  Window window(title, 200, 120);
  o.window = &window;
  test::ScreenReader x;
  ASSERT_TRUE(x.ok());
  int compared = 0, matched = 0;
  RgbImage last_shot, last_frame;
  InteractiveSession* self = nullptr;
  o.on_frame = [&](const SessionFrame& f, const RgbImage& img) {
    if (f.dose_revision == 0 || f.index < 3) return;  // a frame with the dose in it
    // The server may still be drawing the request: look again for a moment.
    for (int attempt = 0; attempt < 20; ++attempt) {
      last_shot = x.window_image(title, 200, 120);
      if (last_shot.rgb == img.rgb) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    last_frame = img;
    ++compared;
    if (last_shot.rgb == img.rgb) ++matched;
    if (compared == 3) self->stop();
  };
  InteractiveSession session(scene->scene, o, SessionDevices{});
  self = &session;
  session.run();
  ASSERT_GT(compared, 0) << "no frame with a dose was presented";
  EXPECT_EQ(matched, compared);
  ASSERT_EQ(last_shot.rgb.size(), last_frame.rgb.size());
  size_t differing = 0;
  for (size_t i = 0; i < last_shot.rgb.size(); ++i)
    differing += last_shot.rgb[i] != last_frame.rgb[i];
  EXPECT_EQ(differing, 0u);
  EXPECT_GT(test::green_blob(last_shot).pixels, 20) << "the dose isosurface is not on screen";
}

TEST(WindowScreenshot, TheControlPanelIsDrawnOverTheFrameAndNowhereElse) {
  test::VirtualDisplay display;
  if (!display.ok()) GTEST_SKIP() << display.why();
  auto scene = test::load_session_scene();
  auto engine = test::start_engine(*scene);
  const int w = 640, h = 400;
  SessionOptions o = test::small_session(*engine, w, h);
  o.max_frames = 60;
  const char* title = "Vista panel test";
  Window window(title, w, h);
  o.window = &window;
  test::ScreenReader x;
  ASSERT_TRUE(x.ok());
  RgbImage shot, frame;
  InteractiveSession* self = nullptr;
  o.on_frame = [&](const SessionFrame& f, const RgbImage& img) {
    if (f.index < 5) return;  // ImGui lays a new window out over its first frames
    shot = x.window_image(title, w, h);
    frame = img;
    self->stop();
  };
  InteractiveSession session(scene->scene, o, SessionDevices{});
  self = &session;
  session.run();
  ASSERT_EQ(shot.rgb.size(), frame.rgb.size());
  // The panel sits at the top left, 300 px wide: it changes pixels there, none to its right.
  long inside = 0, outside = 0;
  for (int y = 0; y < h; ++y)
    for (int xx = 0; xx < w; ++xx) {
      const bool differs = !std::equal(shot.at(xx, y), shot.at(xx, y) + 3, frame.at(xx, y));
      (xx < 320 ? inside : outside) += differs;
    }
  EXPECT_GT(inside, 20000) << "no panel drawn";
  EXPECT_EQ(outside, 0);
}

}  // namespace
}  // namespace vista
