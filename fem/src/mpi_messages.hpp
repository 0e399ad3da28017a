#pragma once
// Messages of numbers between the ranks of an MPI run (private header). A message is two streams,
// integers and reals, each array with its length before it. Each kind of message lists its fields
// once, in a function templated on the archive (fields(archive, message)); Pack writes them and
// Unpack reads them back, so what one rank sends and another receives cannot disagree.
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace gearvib::fem {

/// Writes a message's fields.
class Pack {
 public:
  void value(int v) { ints.push_back(v); }
  void value(unsigned v) { ints.push_back(static_cast<int>(v)); }
  void value(bool v) { ints.push_back(v ? 1 : 0); }
  void value(double v) { reals.push_back(v); }
  void array(const std::vector<int>& v) { length(v.size()), ints.insert(ints.end(), v.begin(), v.end()); }
  void array(const std::vector<char>& v) { length(v.size()), ints.insert(ints.end(), v.begin(), v.end()); }
  void array(const std::vector<double>& v) {
    length(v.size());
    reals.insert(reals.end(), v.begin(), v.end());
  }
  std::vector<int> ints;
  std::vector<double> reals;

 private:
  void length(std::size_t n);
};

/// Reads a message's fields back in the order Pack wrote them; throws std::logic_error for a
/// message shorter than its fields.
class Unpack {
 public:
  Unpack(std::vector<int> ints, std::vector<double> reals) : ints_(std::move(ints)), reals_(std::move(reals)) {}
  void value(int& v) { v = next(); }
  void value(unsigned& v) { v = static_cast<unsigned>(next()); }
  void value(bool& v) { v = next() != 0; }
  void value(double& v) { take_one(v); }
  void array(std::vector<int>& v) { take(ints_, at_, v, static_cast<std::size_t>(next())); }
  void array(std::vector<char>& v) { take(ints_, at_, v, static_cast<std::size_t>(next())); }
  void array(std::vector<double>& v) { take(reals_, real_at_, v, static_cast<std::size_t>(next())); }
  /// Whether every number was read.
  bool done() const { return at_ == ints_.size() && real_at_ == reals_.size(); }

 private:
  int next();
  void take_one(double& v) {
    if (real_at_ >= reals_.size()) throw std::logic_error("MPI message: shorter than its fields");
    v = reals_[real_at_++];
  }
  template <typename T, typename U>
  static void take(const std::vector<T>& from, std::size_t& at, std::vector<U>& into, std::size_t count) {
    if (at + count > from.size()) throw std::logic_error("MPI message: shorter than its fields");
    into.assign(from.begin() + static_cast<std::ptrdiff_t>(at), from.begin() + static_cast<std::ptrdiff_t>(at + count));
    at += count;
  }
  std::vector<int> ints_;
  std::vector<double> reals_;
  std::size_t at_ = 0, real_at_ = 0;
};

/// The tags of the messages (each kind uses `tag`, `tag` + 1 and `tag` + 2).
constexpr int kCellsTag = 31, kReferenceEntriesTag = 41, kFitBodiesTag = 51, kFitValuesTag = 61, kPiecePathTag = 71, kPieceReplyTag = 81,
              kRankProblemTag = 91;

/// Sends a packed message to rank `to`: its two sizes, then its integers and its reals. Throws
/// std::runtime_error naming `what` for a message beyond MPI's int counts, after telling `to` that
/// none comes.
void send_message(const Pack& message, int to, int tag, const std::string& what);
/// Tells rank `to` that no message of kind `tag` comes (receive_message() there throws).
void send_no_message(int to, int tag);
/// Receives a message of kind `tag` from rank `from`; throws std::runtime_error when `from` sent
/// none (send_no_message()).
Unpack receive_message(int from, int tag);

}  // namespace gearvib::fem
