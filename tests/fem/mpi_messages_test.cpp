// The messages between MPI ranks: what one list of fields packs, the same list unpacks.
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "mpi_messages.hpp"
#include "mpi_runtime.hpp"

namespace gearvib {
namespace {

struct Sample {
  int order = 0;
  unsigned dofs = 0;
  bool curved = false;
  std::vector<int> index;
  std::vector<char> counted;
  std::vector<double> weight, corners;
};

template <typename Archive, typename S>
void sample_fields(Archive& a, S& s) {
  a.value(s.order);
  a.value(s.dofs);
  a.value(s.curved);
  a.array(s.index);
  a.array(s.counted);
  a.array(s.weight);
  a.array(s.corners);
}

TEST(MpiMessages, WhatTheFieldsPackTheSameFieldsUnpack) {
  const Sample sent{2, 30, true, {4, -1, 7}, {1, 0}, {0.5, -2.25}, {}};
  fem::Pack pack;
  sample_fields(pack, sent);
  EXPECT_EQ(pack.ints.size(), 3u + 4u + 3u + 2u);  // 3 scalars, 4 lengths, the integers
  fem::Unpack unpack(pack.ints, pack.reals);
  Sample got;
  sample_fields(unpack, got);
  EXPECT_TRUE(unpack.done());
  EXPECT_EQ(got.order, 2);
  EXPECT_EQ(got.dofs, 30u);
  EXPECT_TRUE(got.curved);
  EXPECT_EQ(got.index, sent.index);
  EXPECT_EQ(got.counted, sent.counted);
  EXPECT_EQ(got.weight, sent.weight);
  EXPECT_TRUE(got.corners.empty());
}

TEST(MpiMessages, AShortMessageThrowsAndALongOneIsNotDone) {
  const Sample sent{1, 4, false, {1, 2, 3}, {}, {1.0}, {2.0, 3.0}};
  fem::Pack pack;
  sample_fields(pack, sent);
  std::vector<int> ints = pack.ints;
  ints.pop_back();  // the last integer of `index` lost
  fem::Unpack short_one(ints, pack.reals);
  Sample got;
  EXPECT_THROW(sample_fields(short_one, got), std::logic_error);
  std::vector<double> reals = pack.reals;
  reals.push_back(9.0);
  fem::Unpack long_one(pack.ints, reals);
  sample_fields(long_one, got);
  EXPECT_FALSE(long_one.done());
}

TEST(MpiMessages, ACommandUnpacksToItsKindAndNumbersAndEveryCommandIsOneSize) {
  fem::Command sent;
  sent.kind = fem::CommandKind::eigenpairs;
  sent.nev = 24, sent.ncv = 61, sent.n_rigid = 6, sent.value = 1e-10;
  fem::Pack pack;
  fem::command_fields(pack, static_cast<const fem::Command&>(sent));
  fem::Unpack unpack(pack.ints, pack.reals);
  fem::Command got;
  fem::command_fields(unpack, got);
  EXPECT_TRUE(unpack.done());
  EXPECT_EQ(got.kind, fem::CommandKind::eigenpairs);
  EXPECT_EQ(got.nev, 24);
  EXPECT_EQ(got.ncv, 61);
  EXPECT_EQ(got.n_rigid, 6);
  EXPECT_EQ(got.columns, 0);
  EXPECT_EQ(got.value, 1e-10);
  fem::Command stop;  // a command the workers receive into buffers of one fixed size
  stop.kind = fem::CommandKind::stop;
  stop.status = 2;
  fem::Pack other;
  fem::command_fields(other, static_cast<const fem::Command&>(stop));
  EXPECT_EQ(other.ints.size(), pack.ints.size());
  EXPECT_EQ(other.reals.size(), pack.reals.size());
}

}  // namespace
}  // namespace gearvib
