#include "gearvib/core/output.hpp"

#include <filesystem>
#include <fstream>

#include "gearvib/core/error.hpp"

namespace gearvib::io {

void check_output_path(const std::string& path, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const auto& input : inputs)
    if (fs::exists(path, ec) && fs::equivalent(path, input, ec))
      throw InputError(path + ": refusing to overwrite an input file with output");
  if (fs::is_directory(path, ec)) throw InputError(path + ": cannot write output: it is a directory");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw InputError(path + ": cannot write output: the folder does not exist");
}

void write_output(const std::string& path, const std::string& content, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  check_output_path(path, inputs);
  const fs::path target(path);
  const fs::path temporary = target.string() + ".tmp-gearvib";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write output: the folder does not exist or is not writable");
    out << content;
    out.flush();
    if (!out) {
      fs::remove(temporary, ec);
      throw InputError(path + ": cannot write output: write failed (disk full?)");
    }
  }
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

}  // namespace gearvib::io
