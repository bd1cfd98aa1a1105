// radiomap doctor: checks that this machine can do what radiomap needs (off-screen GL, writable output).
#include <cstdio>
#include <filesystem>

#include "cli.hpp"
#include "radiomap/render/scene_check.hpp"
#include "radiomap/version.hpp"

namespace radiomap::cli {

void register_doctor(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand("doctor",
                                 "Check this machine: create the off-screen OpenGL context (OSMesa, no X server), "
                                 "render a test scene, verify its pixels and write it as a PNG.");
  auto out = std::make_shared<std::string>("radiomap-doctor.png");
  sub->add_option("--out", *out, "Where to write the test image")->capture_default_str();
  reg.add(sub, [out]() {
    const auto report = render::render_check_scene(*out, 320, 240);
    std::printf("radiomap %s\nOpenGL renderer: %s\nOpenGL version:  %s\ntest scene:      %s (%s)\n", kVersion,
                report.gl_renderer.c_str(), report.gl_version.c_str(), *out == "" ? "-" : out->c_str(),
                report.ok ? "pixels as expected" : report.problem.c_str());
    return report.ok ? kOk : kCheckFailed;
  });
}

}  // namespace radiomap::cli
