#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/lumped/scene_template.hpp"

namespace gearvib::app {

void add_init_command(CLI::App& app, InitOptions& o) {
  auto* cmd = app.add_subcommand("init", "write an annotated scene to start from: every key with its unit, default and rule");
  cmd->add_option("file", o.file, "the new scene file (- for standard output); an existing file is never replaced")->required();
  cmd->add_option("--meshes", o.meshes, "meshes n of the transmission, with n - 1 counter-shafts (default 1)")
      ->check(whole_number_in(1, 200));
  cmd->add_flag("-q,--quiet", o.quiet, "print nothing but errors and warnings");
}

int run_init(const InitOptions& o) {
  std::error_code ec;
  if (o.file != "-" && std::filesystem::symlink_status(o.file, ec).type() != std::filesystem::file_type::not_found)
    throw io::InputError(o.file + ": already exists: gearvib init writes only a new file (nothing you wrote is replaced)");
  io::write_output(o.file, lumped::scene_template(o.meshes), {});
  if (!o.quiet && o.file != "-")
    std::cerr << "gearvib init: wrote " << o.file << " (" << o.meshes << (o.meshes == 1 ? " mesh" : " meshes")
              << "); next: gearvib modes " << o.file << "\n";
  return kExitSuccess;
}

}  // namespace gearvib::app
