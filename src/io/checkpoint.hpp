// The checkpoint file: a binary frame around a payload of raw little-endian values, so doubles come
// back bit for bit.
//
//   offset  size  field
//   0       8     magic "DEM2DCKP"
//   8       4     format version (kCheckpointVersion; versions 2 to 4 are still read, 1 refused by name)
//   12      4     stepper kind: 0 central difference, 1 ARKODE (CheckpointKind; files written
//                 before ARKODE checkpoints existed hold 0 here, so they still read as central difference)
//   16      8     payload size P (bytes)
//   24      P     payload (what the run driver writes: run.hpp)
//   24+P    8     FNV-1a 64 of the payload
//
// Files are written through AtomicFile (temporary name, then rename), so a run killed at any moment
// leaves the previous complete checkpoint. read_checkpoint_file refuses (InputError) a file that is
// too short, has another magic or an unknown version, a payload size that does not match the file size,
// or a checksum that does not match.
//
// Versions: 5 adds, for ARKODE, the event search's chatter guard (per slot: the time of its last located
// switch, until when its chattering switches stay off the search, which, and the kinds last located), so that
// a restart under events is the same run; 4 and earlier hold none, and are read with the guard starting
// afresh. 4 adds local damping's state (its cumulative dissipation in the ledger row and, under central
// difference, each body's damping force at the last step, which the next step's trapezoid takes); 3,
// 2 and 1 hold none of it, and 3 and 2 are read as written (local damping 0) and refused for a scene with
// local damping. 3 writes the contact history as a table of named fields (each part's, contact_history.hpp),
// read by name, with the rolling part's only in scenes with rolling resistance, the ledger's rolling
// dissipation, and the boundary state (the box, its sides' rates and the sums at the checkpoint); 2
// (written before the parts declared their history) holds four doubles per slot in the order u_s, normal
// dashpot, shear dashpot, shear spring force, no rolling terms, and the boundary state: it is read as
// such, and refused for a scene with rolling resistance; 1 holds no boundary state and is refused with a
// message that says so.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "detection/contact_list.hpp"
#include "energy/energy_ledger.hpp"
#include "model/scene.hpp"

namespace dem2d {

inline constexpr std::uint32_t kCheckpointVersion = 5;
// The oldest format read, the first with the named history table and the rolling terms, the first with
// local damping's state, and the first with ARKODE's chatter guard.
inline constexpr std::uint32_t kOldestCheckpointVersion = 2;
inline constexpr std::uint32_t kNamedHistoryCheckpointVersion = 3;
inline constexpr std::uint32_t kLocalDampingCheckpointVersion = 4;
inline constexpr std::uint32_t kChatterGuardCheckpointVersion = 5;
inline constexpr char kCheckpointMagic[9] = "DEM2DCKP";

// Which stepper's payload a checkpoint holds (header offset 12).
enum class CheckpointKind : std::uint32_t { central_difference = 0, arkode = 1 };
const char* checkpoint_kind_name(CheckpointKind kind);

std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t hash = 1469598103934665603ull);

// A hash of what a checkpoint must agree with: body count, each body's id, mass, inertia, fixed flag,
// shapes and (in scenes with named materials) material. A checkpoint of another scene is refused with it.
std::uint64_t scene_fingerprint(const Scene& scene);

class CheckpointWriter {
 public:
  void u64(std::uint64_t v) { raw(&v, sizeof v); }
  void f64(double v) { raw(&v, sizeof v); }
  void doubles(const std::vector<double>& v);
  void slots(const std::vector<ContactSlot>& v);
  // The history record: the table of (part, field) names, then the values slot by slot; the rolling
  // part's fields only with_rolling.
  void history(const std::vector<ContactHistory>& v, const std::vector<RollingHistory>& rolling,
               bool with_rolling);
  void row(const LedgerRow& r);
  void text(const std::string& s);
  const std::string& payload() const { return payload_; }

 private:
  void raw(const void* p, std::size_t n) { payload_.append(static_cast<const char*>(p), n); }
  std::string payload_;
};

// Reads what CheckpointWriter wrote; throws InputError naming the file when it runs out.
class CheckpointReader {
 public:
  CheckpointReader(const std::string& payload, const std::string& name,
                   std::uint32_t version = kCheckpointVersion)
      : payload_(payload), name_(name), version_(version) {}
  std::uint32_t version() const { return version_; }
  std::uint64_t u64();
  double f64();
  std::vector<double> doubles();
  std::vector<ContactSlot> slots();
  // The history record into v and, when the record holds the rolling part's fields, rolling (else rolling
  // is left empty).
  void history(std::vector<ContactHistory>& v, std::vector<RollingHistory>& rolling);
  LedgerRow row();
  std::string text();
  void finish() const;  // throws unless every byte was read

 private:
  void raw(void* p, std::size_t n);
  std::size_t count(std::size_t element_size);
  const std::string& payload_;
  std::string name_;
  std::uint32_t version_;
  std::size_t pos_ = 0;
};

void write_checkpoint_file(const std::string& path, const std::string& payload,
                           CheckpointKind kind = CheckpointKind::central_difference);
// kind (if given) receives the header's stepper kind, version its format version; an unknown kind or
// version is refused.
std::string read_checkpoint_file(const std::string& path, CheckpointKind* kind = nullptr,
                                 std::uint32_t* version = nullptr);

}  // namespace dem2d
