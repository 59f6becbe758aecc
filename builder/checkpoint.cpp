#include "builder/checkpoint.hpp"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/error.hpp"

namespace gmp {

namespace {

// A frame's mark, and the record layout's version: a checkpoint of another layout ("GMPPOINT"
// before m2, "GMPPNT02" before K3 and K4) is not recognized, and its points are
// computed again.
constexpr char kMagic[8] = {'G', 'M', 'P', 'P', 'N', 'T', '0', '3'};

uint64_t fnv1a(const char* p, size_t n) {
  uint64_t h = 1469598103934665603ULL;
  for (size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

void put(std::string& b, double x) { b.append(reinterpret_cast<const char*>(&x), sizeof x); }
void put(std::string& b, int64_t x) { b.append(reinterpret_cast<const char*>(&x), sizeof x); }
void put(std::string& b, const Eigen::MatrixXd& m) {
  put(b, static_cast<int64_t>(m.rows()));
  put(b, static_cast<int64_t>(m.cols()));
  b.append(reinterpret_cast<const char*>(m.data()), sizeof(double) * m.size());
}

struct Cursor {
  const char* p;
  const char* end;
  bool ok = true;
  template <class T>
  T get() {
    T x{};
    if (end - p < static_cast<long>(sizeof x)) {
      ok = false;
      return x;
    }
    std::memcpy(&x, p, sizeof x);
    p += sizeof x;
    return x;
  }
  Eigen::MatrixXd matrix() {
    const int64_t r = get<int64_t>(), c = get<int64_t>();
    if (!ok || r < 0 || c < 0 || r > (1 << 28) || c > (1 << 28) || (end - p) / 8 < r * c) {
      ok = false;
      return {};
    }
    Eigen::MatrixXd m(r, c);
    std::memcpy(m.data(), p, sizeof(double) * r * c);
    p += sizeof(double) * r * c;
    return m;
  }
};

void put(std::string& b, const std::vector<Eigen::MatrixXd>& list) {
  put(b, static_cast<int64_t>(list.size()));
  for (const Eigen::MatrixXd& m : list) put(b, m);
}

std::string serialize(const MechanismRecord& r) {
  std::string b;
  put(b, r.theta);
  for (const Eigen::MatrixXd* m :
       {&r.M, &r.K, &r.Kg1, &r.Kg2, &r.prestress_force, &r.Y, &r.load_f, &r.psi, &r.Y2, &r.g1,
        &r.g2, &r.m0, &r.dy0, &r.load_tau, &r.K3, &r.K4})
    put(b, *m);
  for (const std::vector<Eigen::MatrixXd>* l :
       {&r.G1, &r.H, &r.m1, &r.m2, &r.dm0, &r.load_tau_delta, &r.psi_theta, &r.load_K})
    put(b, *l);
  for (const Eigen::VectorXd* v : {&r.thetas, &r.y0, &r.frequency_hz, &r.rotation, &r.mac})
    put(b, Eigen::MatrixXd(*v));
  return b;
}

bool deserialize(const char* p, size_t n, MechanismRecord* r) {
  Cursor c{p, p + n};
  r->theta = c.get<double>();
  for (Eigen::MatrixXd* m :
       {&r->M, &r->K, &r->Kg1, &r->Kg2, &r->prestress_force, &r->Y, &r->load_f, &r->psi, &r->Y2,
        &r->g1, &r->g2, &r->m0, &r->dy0, &r->load_tau, &r->K3, &r->K4})
    *m = c.matrix();
  for (std::vector<Eigen::MatrixXd>* l :
       {&r->G1, &r->H, &r->m1, &r->m2, &r->dm0, &r->load_tau_delta, &r->psi_theta, &r->load_K}) {
    const int64_t count = c.get<int64_t>();
    if (!c.ok || count < 0 || count > 64) return false;
    l->resize(count);
    for (Eigen::MatrixXd& m : *l) m = c.matrix();
  }
  for (Eigen::VectorXd* v : {&r->thetas, &r->y0, &r->frequency_hz, &r->rotation, &r->mac}) {
    const Eigen::MatrixXd m = c.matrix();
    if (m.cols() > 1) return false;  // a vector was stored as one column
    *v = m;
  }
  return c.ok && c.p == c.end;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

}  // namespace

void Checkpoint::read_records(const std::string& path) {
  const std::string data = slurp(path);
  constexpr size_t kHead = sizeof kMagic + 8, kTail = 8;  // magic and length; checksum
  size_t at = 0;
  bool damaged = false;
  while (at < data.size()) {
    // Every size is compared with what is left of the file before it is used, so that no damaged
    // length can make the reader step outside the data.
    const size_t left = data.size() - at;
    uint64_t len = 0, sum = 0;
    if (left >= kHead) std::memcpy(&len, data.data() + at + sizeof kMagic, 8);
    const bool framed = left >= kHead &&
                        std::memcmp(data.data() + at, kMagic, sizeof kMagic) == 0 &&
                        len <= left - kHead && left - kHead - len >= kTail;
    MechanismRecord r;
    if (framed) {
      const char* body = data.data() + at + kHead;
      std::memcpy(&sum, body + len, 8);
      if (fnv1a(body, len) == sum && deserialize(body, len, &r) && r.thetas.size() > 0 &&
          r.thetas.allFinite()) {
        previous_[key(r.thetas)] = std::move(r);
        at += kHead + len + kTail;
        continue;
      }
    }
    // A damaged record, or the incomplete last one of a killed run: skip to the next record's
    // magic (its point, if any, is computed again).
    damaged = true;
    const char* next = static_cast<const char*>(
        memmem(data.data() + at + 1, data.size() - at - 1, kMagic, sizeof kMagic));
    if (!next) break;
    at = static_cast<size_t>(next - data.data());
  }
  if (damaged) damaged_files_.push_back(path);
}

void Checkpoint::prepare(const std::string& database, const std::string& manifest, bool resume,
                         bool force) {
  const std::string dir = folder_for(database);
  struct stat st {};
  const bool exists = stat(dir.c_str(), &st) == 0;
  if (exists && !resume) {
    if (!force)
      throw InputError(
          dir +
          ": an interrupted build left its points here; pass --resume to go on from them, "
          "or --force to start over");
    remove(database);
  }
  if (resume && exists) {
    if (slurp(dir + "/manifest") != manifest)
      throw InputError(
          dir +
          ": was made by a build with another input or other options; --resume needs the same");
    return;
  }
  if (mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST)
    throw InputError(dir + ": cannot create the checkpoint folder (" + std::strerror(errno) + ")");
  const std::string path = dir + "/manifest";
  std::ofstream f(path, std::ios::binary);
  f << manifest;
  f.close();
  if (!f)
    throw InputError(path + ": cannot write the checkpoint manifest (" + std::strerror(errno) +
                     ")");
}

Checkpoint::Checkpoint(const std::string& database, bool resume, int rank, bool writer)
    : dir_(folder_for(database)) {
  if (resume) {
    if (DIR* d = opendir(dir_.c_str())) {
      while (dirent* e = readdir(d)) {
        const std::string name = e->d_name;
        if (name.rfind("points_", 0) == 0) read_records(dir_ + "/" + name);
      }
      closedir(d);
    }
  }
  if (writer) {
    const std::string path =
        dir_ + "/points_" + std::to_string(rank) + "_" + std::to_string(getpid());
    out_ = std::fopen(path.c_str(), "ab");
    GMP_VERIFY(out_, path << ": cannot write the checkpoint (" << std::strerror(errno) << ")");
  }
}

Checkpoint::~Checkpoint() {
  if (out_) std::fclose(out_);
}

void Checkpoint::append(const MechanismRecord& r) {
  if (!out_) return;
  const std::string body = serialize(r);
  const uint64_t len = body.size(), sum = fnv1a(body.data(), body.size());
  std::string rec(kMagic, sizeof kMagic);
  rec.append(reinterpret_cast<const char*>(&len), 8);
  rec += body;
  rec.append(reinterpret_cast<const char*>(&sum), 8);
  GMP_VERIFY(std::fwrite(rec.data(), 1, rec.size(), out_) == rec.size() && std::fflush(out_) == 0 &&
                 fsync(fileno(out_)) == 0,
             dir_ << ": writing the checkpoint failed (" << std::strerror(errno) << ")");
}

void Checkpoint::report(bool resume) const {
  if (resume)
    std::fprintf(stderr, "  resuming: %zu points from the checkpoint\n", previous_.size());
  for (const std::string& f : damaged_files_)
    std::fprintf(stderr,
                 "  warning: %s holds damaged, truncated or foreign records; they are skipped and "
                 "their points computed again\n",
                 f.c_str());
}

void Checkpoint::remove(const std::string& database) {
  const std::string dir = folder_for(database);
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name != "." && name != "..") std::remove((dir + "/" + name).c_str());
    }
    closedir(d);
  }
  rmdir(dir.c_str());
}

}  // namespace gmp
