// Checkpoints of a build, so that an interrupted one (a killed rank, a node failure, Ctrl-C) can
// go on where it stopped with --resume.
//
// Next to the database, `<DB>.partial/` holds a manifest (the input text and every option that
// changes the result) and one append-only file per writing rank and run. Each computed point is
// appended as a record with its length and an FNV-1a checksum and flushed to disk (fsync) before
// the next point starts, so a record is either complete and verified or ignored: a damaged,
// truncated or foreign record is skipped (reported, and its point computed again), never trusted. On --resume all
// valid records of all earlier runs are read back and their points are not computed again; the
// folder is removed once the database is in place.
#pragma once

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "builder/mechanism_point.hpp"

namespace gmp {

/// The checkpoint of a build: its folder and the records of its points (MechanismRecord).
class Checkpoint {
 public:
  static std::string folder_for(const std::string& database) { return database + ".partial"; }

  /// Removes the folder (call once, on rank 0, after the database is in place).
  static void remove(const std::string& database);

  /// Rank 0, before the others construct: creates the folder and writes the manifest. Without
  /// resume an existing folder is an error unless force (it is then cleared); with resume its
  /// manifest must equal `manifest`. @throws gmp::InputError saying what to do.
  static void prepare(const std::string& database, const std::string& manifest, bool resume,
                      bool force);

  /// After prepare() on rank 0: every rank reads the earlier records (if resume); writer ranks
  /// open their own file for appending.
  Checkpoint(const std::string& database, bool resume, int rank, bool writer);
  ~Checkpoint();
  Checkpoint(const Checkpoint&) = delete;
  Checkpoint& operator=(const Checkpoint&) = delete;

  /// A point's key: its rigid coordinates (bit patterns).
  static std::vector<double> key(const Eigen::VectorXd& theta) {
    return {theta.data(), theta.data() + theta.size()};
  }
  /// Records found on --resume, by their rigid coordinates (key), on every rank.
  const std::map<std::vector<double>, MechanismRecord>& previous() const { return previous_; }

  /// Checkpoint files in which a record was damaged, cut short or not ours (found on --resume);
  /// their valid records are used, the rest is computed again.
  const std::vector<std::string>& damaged_files() const { return damaged_files_; }

  /// Appends and syncs a record (writer ranks only). @throws gmp::Error on I/O failure.
  void append(const MechanismRecord& r);

  /// On stderr (rank 0 calls it): how many points a resumed build takes, and the damaged files.
  void report(bool resume) const;

 private:
  std::string dir_;
  std::FILE* out_ = nullptr;
  std::map<std::vector<double>, MechanismRecord> previous_;
  std::vector<std::string> damaged_files_;

  void read_records(const std::string& path);
};

}  // namespace gmp
