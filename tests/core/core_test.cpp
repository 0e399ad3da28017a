// The shared plumbing: number formatting, escaping, the table writer, safe output files and the
// input-error type.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "gearvib/core/error.hpp"
#include "gearvib/core/format.hpp"
#include "gearvib/core/output.hpp"
#include "gearvib/core/status.hpp"
#include "gearvib/core/table.hpp"
#include "gearvib/core/text.hpp"
#include "gearvib/core/vtk.hpp"

namespace gearvib::io {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path fresh_folder(const std::string& name) {
  const fs::path dir = fs::path(GEARVIB_BINARY_DIR) / "test-output" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(Format, ShortestRoundTripAndPrintfForms) {
  EXPECT_EQ(format_number(95.0), "95");
  EXPECT_EQ(format_number(0.02), "0.02");
  EXPECT_EQ(format_number(4e8), "4e+08");
  EXPECT_EQ(std::stod(format_number(0.1 + 0.2)), 0.1 + 0.2);  // round trip, not 0.3
  EXPECT_EQ(format_number(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(format_number(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(format("%.2f Hz", 1234.5678), "1234.57 Hz");
  EXPECT_EQ(percent(0.1234, 1), "12.3 %");
  EXPECT_EQ(percent(-0.5), "-50 %");
  EXPECT_EQ(with_commas(172859), "172,859");
  EXPECT_EQ(with_commas(999), "999");
  EXPECT_EQ(with_commas(1000000), "1,000,000");
  EXPECT_EQ(with_commas(-1234), "-1,234");
  EXPECT_EQ(with_commas(-123), "-123");
}

TEST(Text, EscapesForXmlCsvAndMessages) {
  EXPECT_EQ(xml_escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
  EXPECT_EQ(csv_quote("plain"), "plain");
  EXPECT_EQ(csv_quote("1, (2)"), "\"1, (2)\"");
  EXPECT_EQ(csv_quote("say \"x\""), "\"say \"\"x\"\"\"");
  EXPECT_EQ(printable("a\tb\n\x01"), "a\\tb\\n\\x01");
  EXPECT_EQ(printable(std::string(100, 'x'), 10), "xxxxxxx...");
  EXPECT_EQ(printable("short", 10), "short");
}

TEST(Table, OneSetOfCellsAsCsvMarkdownAndHtml) {
  Table t;
  t.header = {"mode", "why"};
  t.rows = {{"7", "a, b"}, {"8", "<ok>"}};
  t.highlight = {true};
  EXPECT_EQ(t.csv(), "mode,why\n7,\"a, b\"\n8,<ok>\n");
  EXPECT_EQ(t.markdown(), "| mode | why |\n| --- | --- |\n| 7 | a, b |\n| 8 | <ok> |\n");
  EXPECT_EQ(t.html(),
            "<table><tr><th>mode</th><th>why</th></tr>\n<tr class=\"bad\"><td>7</td><td>a, b</td></tr>\n"
            "<tr><td>8</td><td>&lt;ok&gt;</td></tr>\n</table>\n");
  // a noted row (a difference, not a failure) is amber; a failure wins over a note
  t.note = {true, true};
  EXPECT_EQ(t.html(),
            "<table><tr><th>mode</th><th>why</th></tr>\n<tr class=\"bad\"><td>7</td><td>a, b</td></tr>\n"
            "<tr class=\"note\"><td>8</td><td>&lt;ok&gt;</td></tr>\n</table>\n");
}

TEST(Output, WritesThroughATemporaryFileAndNeverOverAnInput) {
  const fs::path dir = fresh_folder("core_output");
  const fs::path input = dir / "scene.toml", out = dir / "out.csv";
  std::ofstream(input) << "title = \"x\"\n";
  write_output(out.string(), "a,b\n", {input.string()});
  EXPECT_EQ(read(out), "a,b\n");
  EXPECT_FALSE(fs::exists(out.string() + ".tmp-gearvib"));
  try {
    write_output(input.string(), "overwritten", {input.string()});
    FAIL() << "an input was overwritten";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), input.string() + ": refusing to overwrite an input file with output");
  }
  EXPECT_EQ(read(input), "title = \"x\"\n");
  EXPECT_THROW(check_output_path((dir / "missing" / "x.csv").string(), {}), InputError);
  EXPECT_THROW(check_output_path(dir.string(), {}), InputError);
}

TEST(Output, WritesThroughASymbolicLinkAndKeepsItAndTheFilesMode) {
  const fs::path dir = fresh_folder("core_link");
  const fs::path real = dir / "real.csv", link = dir / "link.csv", input = dir / "scene.toml";
  std::ofstream(real) << "old\n";
  fs::permissions(real, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  fs::create_symlink("real.csv", link);  // relative, as `ln -s` makes it
  write_output(link.string(), "new\n", {});
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(read(real), "new\n");
  EXPECT_EQ(fs::status(real).permissions(), fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  // A link to an input is an input.
  std::ofstream(input) << "title = \"x\"\n";
  fs::create_symlink(input, dir / "scene_link.toml");
  EXPECT_THROW(write_output((dir / "scene_link.toml").string(), "x", {input.string()}), InputError);
  EXPECT_EQ(read(input), "title = \"x\"\n");
  // A dangling link makes its target.
  fs::create_symlink("later.csv", dir / "dangling.csv");
  write_output((dir / "dangling.csv").string(), "a\n", {});
  EXPECT_EQ(read(dir / "later.csv"), "a\n");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir / "dangling.csv")));
  // A loop of links is refused by name.
  fs::create_symlink("loop_b", dir / "loop_a");
  fs::create_symlink("loop_a", dir / "loop_b");
  try {
    write_output((dir / "loop_a").string(), "x", {});
    FAIL() << "a loop of links was written";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a loop of symbolic links"), std::string::npos) << e.what();
  }
}

TEST(Output, AFifoIsWrittenToAndStaysAFifoAndDashIsStandardOutput) {
  const fs::path dir = fresh_folder("core_fifo");
  const fs::path fifo = dir / "pipe";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // the reading end opened first, without waiting for a writer (the message fits the pipe's buffer)
  const int reader = open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  write_output(fifo.string(), "through the pipe\n", {});
  char buffer[64] = {};
  const ssize_t got = ::read(reader, buffer, sizeof buffer);
  close(reader);
  EXPECT_EQ(std::string(buffer, got > 0 ? static_cast<std::size_t>(got) : 0u), "through the pipe\n");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  testing::internal::CaptureStdout();
  write_output("-", "to stdout\n", {});
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "to stdout\n");
  EXPECT_FALSE(fs::exists("-"));
}

TEST(Output, PreparesAFolderAndRefusesAFileInItsPlace) {
  const fs::path dir = fresh_folder("core_folder");
  const fs::path report = dir / "a" / "b";
  prepare_output_folder(report.string(), {"report.html"}, {}, "report");
  EXPECT_TRUE(fs::is_directory(report));
  std::ofstream(dir / "file") << "x";
  try {
    prepare_output_folder((dir / "file").string(), {"report.html"}, {}, "report");
    FAIL() << "a file was taken as a folder";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "file").string() + ": the report folder is a file");
  }
}

TEST(InputError, RequireNamesTheFieldAndCarriesItsKeyPath) {
  EXPECT_NO_THROW(require(true, "SolveOptions", "modes", "0", "must be >= 1"));
  try {
    require(false, "SolveOptions", "modes", "0", "must be >= 1");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "SolveOptions::modes = 0: must be >= 1");
    EXPECT_EQ(e.key_path(), "SolveOptions::modes");
  }
  EXPECT_EQ(InputError("plain").key_path(), "");
}

TEST(Status, NamesEveryOutcome) {
  EXPECT_STREQ(to_string(Status::success), "success");
  EXPECT_STREQ(to_string(Status::inaccurate), "inaccurate");
  EXPECT_STREQ(to_string(Status::failed), "failed");
}

}  // namespace
TEST(Vtk, AGridOfAHexahedronAndAWedgeAsParaViewReadsIt) {
  VtuGrid g;
  g.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, {2, 0, 0}, {2, 0, 1}};
  g.cells = {{0, 1, 2, 3, 4, 5, 6, 7}, {1, 2, 8, 5, 6, 9}};
  g.cell_body = {0, 3};
  g.vectors = {{"displacement", std::vector<std::array<double, 3>>(10, {0.5, 0, -1})}};
  g.fields = {{"frequency_hz", {21.9, 152.0}}};
  const std::string t = vtu_text(g);
  EXPECT_NE(t.find("<Piece NumberOfPoints=\"10\" NumberOfCells=\"2\">"), std::string::npos);
  EXPECT_NE(t.find("Name=\"offsets\" format=\"ascii\">\n8\n14\n</DataArray>"), std::string::npos) << t;
  EXPECT_NE(t.find("Name=\"types\" format=\"ascii\">\n12\n13\n</DataArray>"), std::string::npos) << t;
  EXPECT_NE(t.find("<PointData Vectors=\"displacement\">"), std::string::npos);
  EXPECT_NE(t.find("Name=\"frequency_hz\" NumberOfTuples=\"2\" format=\"ascii\">\n21.9 152\n"), std::string::npos) << t;
  EXPECT_NE(t.find("Name=\"body\" format=\"ascii\">\n0\n3\n"), std::string::npos);
  g.cells.push_back({0, 1, 2, 3});  // a tetrahedron is none of the two kinds
  EXPECT_THROW(vtu_text(g), std::invalid_argument);
  EXPECT_EQ(pvd_text({{6, "a_mode_06.vtu"}}),
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n"
            "<DataSet timestep=\"6\" group=\"\" part=\"0\" file=\"a_mode_06.vtu\"/>\n</Collection>\n</VTKFile>\n");
}

TEST(Vtk, AModeSeriesWritesOneFilePerModeBesideItsPvdAndRefusesAnotherExtension) {
  const fs::path dir = fresh_folder("core_series");
  const std::string pvd = (dir / "n1.pvd").string();
  write_mode_series(pvd, {5, 6, 13}, [](int m) { return "mode " + std::to_string(m); }, {});
  for (const char* name : {"n1_mode_06.vtu", "n1_mode_07.vtu", "n1_mode_14.vtu"}) EXPECT_TRUE(fs::exists(dir / name)) << name;
  std::ifstream in(dir / "n1_mode_14.vtu");
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "mode 13");
  std::ifstream series(pvd);
  const std::string collection((std::istreambuf_iterator<char>(series)), std::istreambuf_iterator<char>());
  EXPECT_NE(collection.find("timestep=\"14\" group=\"\" part=\"0\" file=\"n1_mode_14.vtu\""), std::string::npos) << collection;
  try {
    write_mode_series((dir / "n1.vtu").string(), {5}, [](int) { return ""; }, {});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "n1.vtu").string() + ": a mode series is a .pvd file (its .vtu files are written beside it)");
  }
  EXPECT_FALSE(fs::exists(dir / "n1_mode_06.vtu.tmp"));
  // nothing is written when one of its files would be an input
  std::ofstream(dir / "m_mode_06.vtu") << "a user's file";
  EXPECT_THROW(write_mode_series((dir / "m.pvd").string(), {5}, [](int) { return "x"; }, {(dir / "m_mode_06.vtu").string()}),
               InputError);
  EXPECT_FALSE(fs::exists(dir / "m.pvd"));
}

}  // namespace gearvib::io
