#include "gearvib/core/output.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>

#include "gearvib/core/error.hpp"

namespace gearvib::io {

void check_output_path(const std::string& path, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path == "-") return;  // standard output
  for (const auto& input : inputs)
    if (fs::exists(path, ec) && fs::equivalent(path, input, ec))
      throw InputError(path + ": refusing to overwrite an input file with output");
  if (fs::is_directory(path, ec)) throw InputError(path + ": cannot write output: it is a directory");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw InputError(path + ": cannot write output: the folder does not exist");
}

namespace {

/// Where a symbolic link finally points (each link read relative to its own folder); `path`
/// itself when it is none. A loop of links is an InputError.
std::filesystem::path link_target(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path at(path);
  for (int hops = 0; fs::is_symlink(fs::symlink_status(at, ec)); ++hops) {
    if (hops == 40) throw InputError(path + ": cannot write output: a loop of symbolic links");
    const fs::path next = fs::read_symlink(at, ec);
    if (ec) throw InputError(path + ": cannot write output: " + ec.message());
    at = next.is_absolute() ? next : at.parent_path() / next;
  }
  return at;
}

/// Writes `content` to an open stream and flushes it; `path` names it in the error.
void write_stream(std::ostream& out, const std::string& path, const std::string& content) {
  out << content;
  out.flush();
  if (!out) throw InputError(path + ": cannot write output: write failed (disk full, or the reader went away?)");
}

}  // namespace

void write_output(const std::string& path, const std::string& content, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path == "-") return write_stream(std::cout, "standard output", content);
  check_output_path(path, inputs);
  // A FIFO, a terminal or another device (/dev/stdout included) is written to as it is: a
  // rename would replace it with a file.
  const fs::file_status followed = fs::status(path, ec);
  if (fs::exists(followed) && !fs::is_regular_file(followed)) {
    std::ofstream out(path, std::ios::binary);
    if (!out) throw InputError(path + ": cannot write output: it cannot be opened for writing");
    return write_stream(out, path, content);
  }
  // A file is replaced whole, through a temporary file beside it and a rename, so that a failed
  // write leaves no half file; a symbolic link is written through, and kept.
  const fs::path target = link_target(path);
  const fs::path temporary = target.string() + ".tmp-gearvib";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write output: the folder does not exist or is not writable");
    try {
      write_stream(out, path, content);
    } catch (const InputError&) {
      out.close();
      fs::remove(temporary, ec);
      throw;
    }
  }
  if (fs::exists(followed)) fs::permissions(temporary, followed.permissions(), ec);  // the file keeps its mode
  fs::rename(temporary, target, ec);
  if (ec) {
    fs::remove(temporary, ec);
    throw InputError(path + ": cannot write output: " + ec.message());
  }
}

void prepare_output_folder(const std::string& dir, const std::vector<std::string>& names,
                           const std::vector<std::string>& inputs, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw InputError(dir + ": the " + what + " folder is a file");
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create the " + what + " folder: " + ec.message());
  for (const auto& name : names) check_output_path((fs::path(dir) / name).string(), inputs);
}

void prepare_output_prefix(const std::string& prefix, const std::vector<std::string>& suffixes,
                           const std::vector<std::string>& inputs) {
  const auto slash = prefix.find_last_of('/');
  if (slash != std::string::npos && slash > 0) prepare_output_folder(prefix.substr(0, slash), {}, inputs, "plot");
  for (const auto& suffix : suffixes) check_output_path(prefix + suffix, inputs);
}

}  // namespace gearvib::io
