// iom-sim-render: renders a contact sheet of simulated instances and
// encounters for people to look at, or times the renderer (--bench).
//
//   iom-sim-render --out sheet.png [--task all] [--instances 10]
//                  [--encounters 6] [--difficulty 0.6] [--lookalike] [--states]
//   iom-sim-render --bench [--iterations 300] [--difficulty 0.6] [--threads 1]
//
// Sheet rows are instances (with --lookalike every second row is a
// look-alike of the row above); the first column is the canonical view, the
// others are encounters at --difficulty, or with --states the articulated
// states an encounter passes through.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "robot/sim/render/appearance.h"
#include "robot/sim/render/render.h"
#include "robot/sim/render/rng.h"

namespace {

using iom::sim::Appearance;
using iom::sim::RenderState;

struct Options {
  std::string out = "sim-render-sheet.png";
  std::string task = "all";
  int first = 0;  // index of the first instance (row) to show
  int instances = 10;
  int encounters = 6;
  uint64_t seed = 1;
  double difficulty = 0.6;
  bool lookalike = false;
  bool states = false;
  bool bench = false;
  int iterations = 300;
  int width = 640, height = 480;
  int threads = -1;  // OpenCV worker threads for --bench; -1 keeps its default
  double thumb = 0.4;
};

std::string TaskFor(const Options& o, int row) {
  if (o.task != "all") return o.task;
  const auto tasks = iom::sim::CatalogTasks();
  return std::string(tasks[static_cast<size_t>(row) % tasks.size()]);
}

// The states an encounter typically passes through, in order.
RenderState StateAt(int column) {
  static const RenderState kStates[] = {
      {},
      {.turn = 0.125},
      {.turn = 0.375, .released = true},
      {.open = 0.35, .turn = 0.5, .lift = 0.3, .released = true},
      {.open = 0.7,
       .turn = 0.5,
       .lift = 0.7,
       .released = true,
       .light_on = true},
      {.open = 1.0,
       .turn = 0.5,
       .lift = 1.0,
       .released = true,
       .light_on = true},
  };
  return kStates[static_cast<size_t>(column) % std::size(kStates)];
}

// Row `row`'s instance: a random one, or with --lookalike on odd rows a
// twin of the row above.
Appearance InstanceFor(const Options& o, int row) {
  const uint64_t seed = iom::sim::MixSeed(o.seed, static_cast<uint64_t>(row));
  if (o.lookalike && row % 2 == 1) {
    return iom::sim::LookAlike(InstanceFor(o, row - 1), seed);
  }
  return iom::sim::RandomAppearance(TaskFor(o, row), seed);
}

// Renders one encounter into a sheet cell, as iomd would receive it: after
// JPEG at the view's quality.
void DrawCell(const Options& o, const Appearance& a, uint64_t instance, int col,
              cv::Mat& cell) {
  const double d = (col == 0 || o.states) ? 0.0 : o.difficulty;
  const auto view = iom::sim::RandomView(
      iom::sim::MixSeed(instance, static_cast<uint64_t>(col)), d);
  const cv::Mat rendered = iom::sim::Render(
      a, view, o.states ? StateAt(col) : RenderState{}, {o.width, o.height});
  const auto decoded =
      iom::sim::DecodeImage(iom::sim::EncodeJpeg(rendered, view.jpeg_quality));
  cv::resize(decoded.ok() ? *decoded : rendered, cell, cell.size(), 0, 0,
             cv::INTER_AREA);
  cv::rectangle(cell, {0, 0, cell.cols, cell.rows}, cv::Scalar::all(255), 1);
}

int WriteSheet(const Options& o) {
  const cv::Size thumb(static_cast<int>(o.width * o.thumb),
                       static_cast<int>(o.height * o.thumb));
  cv::Mat sheet(thumb.height * o.instances, thumb.width * o.encounters, CV_8UC3,
                cv::Scalar::all(255));
  for (int i = 0; i < o.instances; ++i) {
    const int row = o.first + i;
    const Appearance a = InstanceFor(o, row);
    const uint64_t instance =
        iom::sim::MixSeed(o.seed, static_cast<uint64_t>(row));
    for (int col = 0; col < o.encounters; ++col) {
      cv::Mat cell = sheet(cv::Rect(col * thumb.width, i * thumb.height,
                                    thumb.width, thumb.height));
      DrawCell(o, a, instance, col, cell);
    }
    const bool twin = o.lookalike && row % 2 == 1;
    const std::string caption =
        a.task + (twin ? " (look-alike)" : "") + " #" + std::to_string(row);
    cv::rectangle(sheet, {0, i * thumb.height, thumb.width, 16},
                  cv::Scalar::all(0), cv::FILLED);
    cv::putText(sheet, caption, {4, i * thumb.height + 12},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar::all(255), 1,
                cv::LINE_AA);
  }
  if (!cv::imwrite(o.out, sheet)) {
    std::fprintf(stderr, "iom-sim-render: cannot write %s\n", o.out.c_str());
    return 1;
  }
  std::printf("wrote %s (%dx%d)\n", o.out.c_str(), sheet.cols, sheet.rows);
  return 0;
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

// CPU time of the whole process (all threads), so that the figure stays
// meaningful when other work shares the machine.
double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 +
         static_cast<double>(t.tv_nsec) / 1e6;
}

void Report(const char* what, const std::vector<double>& ms) {
  double mean = 0;
  for (double m : ms) mean += m / static_cast<double>(ms.size());
  std::printf("  %-14s mean %6.2f ms  p50 %6.2f  p95 %6.2f  max %6.2f\n", what,
              mean, Percentile(ms, 0.5), Percentile(ms, 0.95),
              Percentile(ms, 1.0));
}

int Bench(const Options& o) {
  using Clock = std::chrono::steady_clock;
  if (o.threads >= 0) cv::setNumThreads(o.threads);
  const cv::Size frame(o.width, o.height);
  // The first frame builds the shared noise field; keep it out of the figures.
  (void)iom::sim::Render(iom::sim::RandomAppearance("door", 0),
                         iom::sim::RandomView(0, 1.0), {}, frame);
  std::vector<double> wall, cpu, jpeg;
  for (int i = 0; i < o.iterations; ++i) {
    const uint64_t seed = iom::sim::MixSeed(o.seed, static_cast<uint64_t>(i));
    const Appearance a = iom::sim::RandomAppearance(TaskFor(o, i), seed);
    const auto view = iom::sim::RandomView(seed, o.difficulty);
    const auto t0 = Clock::now();
    const double c0 = ProcessCpuMs();
    const cv::Mat image = iom::sim::Render(a, view, StateAt(i), frame);
    const double c1 = ProcessCpuMs();
    const auto t1 = Clock::now();
    const std::string bytes = iom::sim::EncodeJpeg(image, view.jpeg_quality);
    const auto t2 = Clock::now();
    wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    cpu.push_back(c1 - c0);
    jpeg.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  std::printf(
      "Render %dx%d, difficulty %.2f, %d frames over all tasks and states:\n",
      o.width, o.height, o.difficulty, o.iterations);
  Report("render wall", wall);
  Report("render cpu", cpu);
  Report("jpeg encode", jpeg);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "Render simulated object instances (contact sheet) or time the renderer"};
  app.add_option("--out", o.out, "PNG file for the contact sheet");
  app.add_option("--task", o.task,
                 "a task name, or 'all' to cycle through the catalog");
  app.add_option("--first", o.first, "index of the first instance shown")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--instances", o.instances, "rows")->check(CLI::Range(1, 200));
  app.add_option("--encounters", o.encounters, "columns")
      ->check(CLI::Range(1, 50));
  app.add_option("--seed", o.seed, "base seed");
  app.add_option("--difficulty", o.difficulty, "view difficulty in [0, 1]")
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--lookalike", o.lookalike,
               "make every second row a look-alike of the row above");
  app.add_flag("--states", o.states,
               "columns show articulated states instead of views");
  app.add_flag("--bench", o.bench,
               "time the renderer instead of writing a sheet");
  app.add_option("--iterations", o.iterations, "frames to time with --bench")
      ->check(CLI::Range(1, 100000));
  app.add_option("--threads", o.threads,
                 "OpenCV threads for --bench (default: OpenCV's)")
      ->check(CLI::Range(0, 256));
  app.add_option("--width", o.width, "frame width")
      ->check(CLI::Range(32, 4096));
  app.add_option("--height", o.height, "frame height")
      ->check(CLI::Range(32, 4096));
  app.add_option("--thumb", o.thumb, "thumbnail scale on the sheet")
      ->check(CLI::Range(0.05, 1.0));
  CLI11_PARSE(app, argc, argv);
  return o.bench ? Bench(o) : WriteSheet(o);
}
