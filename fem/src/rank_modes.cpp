// The modes kept on the ranks of an MPI run (rank_modes.hpp).
#include "rank_modes.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <stdexcept>
#include <string>

#include "gearvib/fem/mpi.hpp"
#include "assembled_rows.hpp"
#include "rank_dofs.hpp"

namespace gearvib::fem {

namespace {

RankModes g_modes;

Command command(CommandKind kind, int columns = 0) {
  Command c;
  c.kind = kind, c.columns = columns;
  return c;
}

/// The order and signs of a reorder, from rank 0 to every rank.
void broadcast_reorder(std::vector<int>& order, std::vector<double>& sign) {
  int count = static_cast<int>(order.size());
  MPI_Bcast(&count, 1, MPI_INT, 0, solve_communicator());
  order.resize(static_cast<std::size_t>(count)), sign.resize(static_cast<std::size_t>(count));
  MPI_Bcast(order.data(), count, MPI_INT, 0, solve_communicator());
  MPI_Bcast(sign.data(), count, MPI_DOUBLE, 0, solve_communicator());
}

/// In place where it can be (a permutation of every column, or the first columns kept): the
/// modes are the largest thing a rank holds after its factor.
void reorder_here(const std::vector<int>& order, const std::vector<double>& sign) {
  Eigen::MatrixXd& x = g_modes.local;
  const auto count = static_cast<Eigen::Index>(order.size());
  bool prefix = count <= x.cols();
  for (Eigen::Index j = 0; prefix && j < count; ++j) prefix = order[static_cast<std::size_t>(j)] == j;
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  bool permutation = count == x.cols();
  for (Eigen::Index j = 0; permutation && j < count; ++j) permutation = sorted[static_cast<std::size_t>(j)] == j;
  if (prefix) {
    x.conservativeResize(Eigen::NoChange, count);
  } else if (permutation) {  // column j takes column order[j], cycle by cycle
    std::vector<char> done(static_cast<std::size_t>(count), 0);
    Eigen::VectorXd held;
    for (Eigen::Index start = 0; start < count; ++start) {
      if (done[static_cast<std::size_t>(start)]) continue;
      held = x.col(start);
      Eigen::Index j = start;
      for (;;) {
        done[static_cast<std::size_t>(j)] = 1;
        const Eigen::Index from = order[static_cast<std::size_t>(j)];
        if (from == start) {
          x.col(j) = held;
          break;
        }
        x.col(j) = x.col(from);
        j = from;
      }
    }
  } else {
    Eigen::MatrixXd reordered(x.rows(), count);
    for (Eigen::Index j = 0; j < count; ++j) reordered.col(j) = x.col(order[static_cast<std::size_t>(j)]);
    x = std::move(reordered);
  }
  for (Eigen::Index j = 0; j < count; ++j)
    if (sign[static_cast<std::size_t>(j)] != 1.0) x.col(j) *= sign[static_cast<std::size_t>(j)];
}

/// This rank's part of kept_extremes(): the rows from `limit` on (the reference and extra rows,
/// the last rank's) to every rank; its largest |value| over its own FE coordinates, free and tied
/// (RankDofs::largest_values()), gathered on rank 0 with the coordinate.
ModeExtremes extremes_here(int limit) {
  const Eigen::MatrixXd& x = g_modes.local;
  const int modes = static_cast<int>(x.cols()), first = g_modes.first();
  const int ranks = mpi_ranks(), last = ranks - 1;
  const bool root = mpi_rank() == 0;
  const int n = g_modes.firsts.back();
  if (g_modes.firsts[static_cast<std::size_t>(last)] > limit) throw std::logic_error("kept_extremes: reference rows off the last rank");
  ModeExtremes out;
  out.tail.resize(std::max(n - limit, 0), modes);
  if (mpi_rank() == last) out.tail = x.bottomRows(out.tail.rows());
  MPI_Bcast(out.tail.data(), static_cast<int>(out.tail.size()), MPI_DOUBLE, last, solve_communicator());
  std::vector<double> value, coordinate;
  rank_dofs()->largest_values(x, first, out.tail, value, coordinate);
  std::vector<double> all_values(root ? static_cast<std::size_t>(modes * ranks) : 0), all_coordinates(all_values.size());
  MPI_Gather(value.data(), modes, MPI_DOUBLE, all_values.data(), modes, MPI_DOUBLE, 0, solve_communicator());
  MPI_Gather(coordinate.data(), modes, MPI_DOUBLE, all_coordinates.data(), modes, MPI_DOUBLE, 0, solve_communicator());
  if (!root) return out;
  // the largest over the ranks; on a tie the first coordinate, which the lowest rank holds
  out.value.assign(static_cast<std::size_t>(modes), 0.0);
  out.coordinate.assign(static_cast<std::size_t>(modes), -1.0);
  for (int r = 0; r < ranks; ++r)
    for (int j = 0; j < modes; ++j) {
      const auto at = static_cast<std::size_t>(r * modes + j);
      if (std::abs(all_values[at]) > std::abs(out.value[static_cast<std::size_t>(j)]))
        out.value[static_cast<std::size_t>(j)] = all_values[at], out.coordinate[static_cast<std::size_t>(j)] = all_coordinates[at];
    }
  return out;
}

/// This rank's rows of `phi` (rank 0's, whole; `modes` columns) scattered by `firsts`, kept.
void scatter_here(const Eigen::MatrixXd& phi, std::vector<int> firsts, int modes) {
  const bool root = mpi_rank() == 0;
  int size = static_cast<int>(firsts.size());
  MPI_Bcast(&size, 1, MPI_INT, 0, solve_communicator());
  firsts.resize(static_cast<std::size_t>(size));
  MPI_Bcast(firsts.data(), size, MPI_INT, 0, solve_communicator());
  g_modes.firsts = firsts;
  g_modes.local.resize(firsts[static_cast<std::size_t>(mpi_rank()) + 1] - g_modes.first(), modes);
  const std::vector<int> counts = rows_of_each_rank(firsts);
  for (int j = 0; j < modes; ++j)
    MPI_Scatterv(root ? phi.col(j).data() : nullptr, counts.data(), firsts.data(), MPI_DOUBLE, g_modes.local.col(j).data(),
                 static_cast<int>(g_modes.local.rows()), MPI_DOUBLE, 0, solve_communicator());
}

/// This rank's part of gather_kept_modes().
Eigen::MatrixXd gather_here() {
  const int modes = static_cast<int>(g_modes.local.cols());
  const bool root = mpi_rank() == 0;
  const int n = g_modes.firsts.back();
  Eigen::MatrixXd all(root ? n : 0, modes);
  const std::vector<int> counts = rows_of_each_rank(g_modes.firsts);
  for (int j = 0; j < modes; ++j)
    MPI_Gatherv(g_modes.local.col(j).data(), static_cast<int>(g_modes.local.rows()), MPI_DOUBLE, root ? all.col(j).data() : nullptr,
                counts.data(), g_modes.firsts.data(), MPI_DOUBLE, 0, solve_communicator());
  return all;
}

}  // namespace

RankModes& kept_modes() { return g_modes; }

bool modes_on_ranks() { return mpi_ranks() > 1 && !g_modes.firsts.empty(); }

Eigen::MatrixXd kept_values(const std::vector<int>& rows) {
  const int ranks = mpi_ranks(), modes = static_cast<int>(g_modes.local.cols()), first = g_modes.first();
  const MPI_Comm comm = solve_communicator();
  // the rows asked of each rank (ascending rows: grouped by their owner, ranks ascending)
  std::vector<int> asked(static_cast<std::size_t>(ranks), 0), asked_at(asked.size(), 0);
  for (const int r : rows) ++asked[static_cast<std::size_t>(rank_of_row(g_modes.firsts, r))];
  for (int r = 1; r < ranks; ++r) asked_at[static_cast<std::size_t>(r)] = asked_at[static_cast<std::size_t>(r) - 1] + asked[static_cast<std::size_t>(r) - 1];
  std::vector<int> given(asked.size()), given_at(asked.size(), 0);
  MPI_Alltoall(asked.data(), 1, MPI_INT, given.data(), 1, MPI_INT, comm);
  for (int r = 1; r < ranks; ++r) given_at[static_cast<std::size_t>(r)] = given_at[static_cast<std::size_t>(r) - 1] + given[static_cast<std::size_t>(r) - 1];
  const long long total_given = static_cast<long long>(given_at.back()) + given.back();
  if (static_cast<long long>(rows.size()) * modes > INT_MAX || total_given * modes > INT_MAX)
    throw std::logic_error("kept_values: more than 2^31 values between two ranks");
  std::vector<int> wanted(static_cast<std::size_t>(total_given));
  MPI_Alltoallv(rows.data(), asked.data(), asked_at.data(), MPI_INT, wanted.data(), given.data(), given_at.data(), MPI_INT, comm);
  // the answers, row by row with every mode
  std::vector<double> answers(wanted.size() * static_cast<std::size_t>(modes));
  for (std::size_t k = 0; k < wanted.size(); ++k)
    for (int j = 0; j < modes; ++j) answers[k * static_cast<std::size_t>(modes) + static_cast<std::size_t>(j)] = g_modes.local(wanted[k] - first, j);
  for (auto* v : {&asked, &asked_at, &given, &given_at})
    for (int& c : *v) c *= modes;
  std::vector<double> values(rows.size() * static_cast<std::size_t>(modes));
  MPI_Alltoallv(answers.data(), given.data(), given_at.data(), MPI_DOUBLE, values.data(), asked.data(), asked_at.data(), MPI_DOUBLE, comm);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const RowMajor>(values.data(), static_cast<Eigen::Index>(rows.size()), modes);
}

void keep_on_ranks(const Eigen::MatrixXd& phi, const std::vector<int>& firsts) {
  if (phi.rows() != firsts.back()) throw std::logic_error("keep_on_ranks: modes of the wrong length");
  broadcast_command(command(CommandKind::scatter_modes, static_cast<int>(phi.cols())));
  scatter_here(phi, firsts, static_cast<int>(phi.cols()));
}

void reorder_kept_modes(const std::vector<int>& order, const std::vector<double>& sign) {
  broadcast_command(command(CommandKind::reorder_modes));
  std::vector<int> o = order;
  std::vector<double> s = sign;
  broadcast_reorder(o, s);
  reorder_here(o, s);
}

ModeExtremes kept_extremes(int limit) {
  broadcast_command(command(CommandKind::mode_extremes, limit));
  return extremes_here(limit);
}

Eigen::MatrixXd gather_kept_modes() {
  broadcast_command(command(CommandKind::gather_modes));
  return gather_here();
}

void drop_kept_modes() {
  broadcast_command(command(CommandKind::drop_modes));
  g_modes = RankModes();
}

void run_rank_modes_command(const Command& c) {
  switch (c.kind) {
    case CommandKind::reorder_modes: {
      std::vector<int> order;
      std::vector<double> sign;
      broadcast_reorder(order, sign);
      reorder_here(order, sign);
      break;
    }
    case CommandKind::mode_extremes: extremes_here(c.columns); break;
    case CommandKind::gather_modes: gather_here(); break;
    case CommandKind::drop_modes: g_modes = RankModes(); break;
    case CommandKind::scatter_modes: scatter_here(Eigen::MatrixXd(), {}, c.columns); break;
    default: throw std::logic_error("run_rank_modes_command: not a command of the kept modes");
  }
}

}  // namespace gearvib::fem
