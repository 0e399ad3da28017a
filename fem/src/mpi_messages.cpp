// Messages of numbers between ranks (mpi_messages.hpp).
#include "mpi_messages.hpp"

#include <climits>
#include <stdexcept>

#include <petscsys.h>

namespace gearvib::fem {

void Pack::length(std::size_t n) {
  if (n > static_cast<std::size_t>(INT_MAX)) throw std::runtime_error("MPI message: an array of more than 2^31 numbers");
  ints.push_back(static_cast<int>(n));
}

int Unpack::next() {
  if (at_ >= ints_.size()) throw std::logic_error("MPI message: shorter than its fields");
  return ints_[at_++];
}

void send_no_message(int to, int tag) {
  long long none[2] = {-1, -1};
  MPI_Send(none, 2, MPI_LONG_LONG, to, tag, PETSC_COMM_WORLD);
}

void send_message(const Pack& message, int to, int tag, const std::string& what) {
  long long sizes[2] = {static_cast<long long>(message.ints.size()), static_cast<long long>(message.reals.size())};
  if (sizes[0] > INT_MAX || sizes[1] > INT_MAX) {
    send_no_message(to, tag);
    throw std::runtime_error(what + " are more than 2^31 numbers: use more ranks");
  }
  MPI_Send(sizes, 2, MPI_LONG_LONG, to, tag, PETSC_COMM_WORLD);
  MPI_Send(message.ints.data(), static_cast<int>(sizes[0]), MPI_INT, to, tag + 1, PETSC_COMM_WORLD);
  MPI_Send(message.reals.data(), static_cast<int>(sizes[1]), MPI_DOUBLE, to, tag + 2, PETSC_COMM_WORLD);
}

Unpack receive_message(int from, int tag) {
  long long sizes[2] = {0, 0};
  MPI_Recv(sizes, 2, MPI_LONG_LONG, from, tag, PETSC_COMM_WORLD, MPI_STATUS_IGNORE);
  if (sizes[0] < 0) throw std::runtime_error("rank " + std::to_string(from) + " sent no message");  // and reports why itself
  std::vector<int> ints(static_cast<std::size_t>(sizes[0]));
  std::vector<double> reals(static_cast<std::size_t>(sizes[1]));
  MPI_Recv(ints.data(), static_cast<int>(ints.size()), MPI_INT, from, tag + 1, PETSC_COMM_WORLD, MPI_STATUS_IGNORE);
  MPI_Recv(reals.data(), static_cast<int>(reals.size()), MPI_DOUBLE, from, tag + 2, PETSC_COMM_WORLD, MPI_STATUS_IGNORE);
  return Unpack(std::move(ints), std::move(reals));
}

}  // namespace gearvib::fem
