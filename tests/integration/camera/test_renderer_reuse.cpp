// Render-context reuse (OffscreenRenderer's process-wide cache): a renderer that takes a cached
// OSMesa context — and its mjrContext when the render model is identical — renders the same
// bytes as a renderer of a fresh process, also after renderers of another size, of another
// model and of the multisampled (off-screen) path used that context in between.
//
// The reference frames come from a child process (forked before this process has any
// context), so no cached context can be involved in them.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "plant/plant.hpp"
#include "sensing/renderer.hpp"

namespace ibvs {
namespace {

namespace fs = std::filesystem;

/// One kind of renderer of the sequence: its name, image size, plant and options.
struct Kind {
  std::string name;
  int width, height;
  bool other_model;  ///< a larger board and discs (another render model)
  int multisamples;
};

const std::vector<Kind>& Kinds() {
  static const std::vector<Kind> kinds{{"a", 700, 700, false, 0},
                                       {"b", 640, 480, false, 0},
                                       {"c", 700, 700, true, 0},
                                       {"m", 700, 700, false, 4}};
  return kinds;
}

PlantParams ParamsOf(const Kind& k) {
  PlantParams p;
  if (k.other_model) {
    p.target.board_length_m = 0.9;
    p.target.disc_radius_m = 0.06;
  }
  return p;
}

/// Poses far and near, tilted, out of view (ground only) and one too low for cropping (the
/// board reaches behind the near plane: the whole image is rendered).
std::vector<InitialState> Poses() {
  std::vector<InitialState> poses(5);
  poses[1].p_NB_N = Vec3(0.0, 0.0, -1.0), poses[1].euler = {0.0, 0.0, 0.0};
  poses[2].p_NB_N = Vec3(-0.4, 0.3, -2.0), poses[2].euler = {-0.3, 0.25, 2.0};
  poses[3].p_NB_N = Vec3(4.0, 4.0, -1.0), poses[3].euler = {0.0, 0.0, 0.0};
  poses[4].p_NB_N = Vec3(0.45, 0.0, -0.006), poses[4].euler = {0.0, 0.0, 0.0};
  return poses;
}

/// Renders every pose with one renderer of kind `k`; `reused` gets its reuse flags. With
/// `settle`, the renderer then renders two mirror-image hovers (the same window size) until its
/// buffer is bound with exactly the window, and its context is cached bound so.
std::vector<cv::Mat> RenderAll(const Kind& k, std::pair<bool, bool>* reused = nullptr,
                               bool settle = false) {
  QuadrotorPlant plant(ParamsOf(k));
  RenderOptions opt;
  opt.multisamples = k.multisamples;
  OffscreenRenderer r(plant.model(), plant.camera_id(), ThesisFieldOfView(k.width, k.height), opt);
  if (reused) *reused = {r.reused_context(), r.reused_mujoco_context()};
  std::vector<cv::Mat> frames;
  for (const InitialState& x0 : Poses()) {
    plant.Reset(x0);
    frames.push_back(r.Render(plant.data()).gray.clone());
  }
  if (settle) {
    InitialState hover;
    hover.p_NB_N = Vec3(0.0, 0.0, -1.0);
    for (int i = 0; i < 70; ++i) {
      hover.euler = {0.0, 0.0, i % 2 ? 0.3 : -0.3};
      plant.Reset(hover);
      r.Render(plant.data());
    }
    EXPECT_EQ(r.buffer_size(), r.last_render_window().size());
  }
  return frames;
}

fs::path FramePath(const fs::path& dir, const std::string& kind, size_t i) {
  return dir / (kind + "_" + std::to_string(i) + ".gray");
}

// Run in a forked child only (before this process has any context): writes the fresh
// renderers' frames of every kind; false when a file cannot be written.
bool WriteReference(const fs::path& dir) {
  for (const Kind& k : Kinds()) {
    // A fresh context for every kind: nothing of a previous kind may be reused.
    OffscreenRenderer::ReleaseCachedContexts();
    const std::vector<cv::Mat> frames = RenderAll(k);
    for (size_t i = 0; i < frames.size(); ++i) {
      std::ofstream out(FramePath(dir, k.name, i), std::ios::binary);
      out.write(reinterpret_cast<const char*>(frames[i].data),
                static_cast<std::streamsize>(frames[i].total()));
      if (!out.good()) return false;
    }
  }
  return true;
}

cv::Mat ReadFrame(const fs::path& path, int width, int height) {
  cv::Mat m(height, width, CV_8UC1);
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(m.data), static_cast<std::streamsize>(m.total()));
  EXPECT_TRUE(in.good()) << path;
  return m;
}

TEST(RendererReuse, ReusedContextsRenderTheFramesOfAFreshProcess) {
  // Reference frames from a fresh process.
  const fs::path dir = fs::temp_directory_path() /
                       ("ibvs_render_reuse_" + std::to_string(static_cast<long>(getpid())));
  fs::create_directories(dir);
  // fork before this process creates any context (ctest runs each test in its own process).
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(WriteReference(dir) ? 0 : 1);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "reference process: " << status;

  // The sequence: a fresh, another size, another model in a's context, a again (its
  // mjrContext was c's: a new one), a again (everything reused; it leaves its buffer bound
  // with its settled window), a again from that binding, the multisampled path in that
  // context, a after it, b. Expected flags: (reused context, reused mjrContext).
  OffscreenRenderer::ReleaseCachedContexts();
  struct Step {
    std::string kind;
    std::pair<bool, bool> reused;
    bool settle;
  };
  const std::vector<Step> sequence{
      {"a", {false, false}, false}, {"b", {false, false}, false}, {"c", {true, false}, false},
      {"a", {true, false}, false},  {"a", {true, true}, true},    {"a", {true, true}, true},
      {"m", {true, false}, false},  {"a", {true, false}, false},  {"b", {true, true}, false}};
  for (size_t s = 0; s < sequence.size(); ++s) {
    const std::string& name = sequence[s].kind;
    const std::pair<bool, bool>& expected = sequence[s].reused;
    const Kind& k = *std::find_if(Kinds().begin(), Kinds().end(),
                                  [&](const Kind& kind) { return kind.name == name; });
    std::pair<bool, bool> reused;
    const std::vector<cv::Mat> frames = RenderAll(k, &reused, sequence[s].settle);
    EXPECT_EQ(reused, expected) << "step " << s << " (" << name << ")";
    for (size_t i = 0; i < frames.size(); ++i) {
      const cv::Mat ref = ReadFrame(FramePath(dir, name, i), k.width, k.height);
      EXPECT_EQ(cv::norm(frames[i], ref, cv::NORM_INF), 0.0)
          << "step " << s << " (" << name << "), pose " << i << ": "
          << cv::countNonZero(frames[i] != ref) << " pixels differ";
    }
  }
  fs::remove_all(dir);
}

// Two renderers alive at once take turns with their contexts; a third of the same size as the
// first, made while both live, gets a context of its own.
TEST(RendererReuse, LiveRenderersNeverShareAContext) {
  OffscreenRenderer::ReleaseCachedContexts();
  QuadrotorPlant plant{PlantParams()};
  plant.Reset(InitialState{});
  const CameraIntrinsics K = ThesisFieldOfView(700, 700);
  auto first = std::make_unique<OffscreenRenderer>(plant.model(), plant.camera_id(), K);
  const cv::Mat expected = first->Render(plant.data()).gray.clone();
  first.reset();  // cached
  OffscreenRenderer a(plant.model(), plant.camera_id(), K);
  OffscreenRenderer b(plant.model(), plant.camera_id(), K);
  EXPECT_TRUE(a.reused_context());
  EXPECT_FALSE(b.reused_context());
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(cv::norm(a.Render(plant.data()).gray, expected, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(b.Render(plant.data()).gray, expected, cv::NORM_INF), 0.0);
  }
}

}  // namespace
}  // namespace ibvs
