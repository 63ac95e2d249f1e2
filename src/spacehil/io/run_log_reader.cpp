// Run-log reader and CSV export.
//
// Opening, in this order, until one works:
//   1. a plain read-only open (a closed log);
//   2. a SWMR-read open (a log whose writer died or is still running: the superblock says
//      "open for SWMR write");
//   3. a read-only open that skips the end-of-file check and ignores the superblock's status
//      flags (a file shorter than its metadata says: partly copied, disk full; or one whose
//      writer died while adding the final attributes). These are the two private properties
//      h5clear uses; rows beyond the end of the file are then found from the chunk addresses
//      and left out (HDF5 would return zeros for them).
#include "spacehil/io/run_log_reader.hpp"

#include "spacehil/io/hdf5_id.hpp"

#include <hdf5.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include "spacehil/io/run_log.hpp"

namespace spacehil::io {
namespace {

namespace fs = std::filesystem;
using detail::take_hdf5_error;

using detail::Id;

// The HDF5 signature at offset 0, 512, 1024, 2048, ... (a user block may precede it).
bool has_hdf5_signature(const std::string& path, std::uintmax_t size) {
  static constexpr unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  for (std::uintmax_t offset = 0; offset + 8 <= size; offset = offset == 0 ? 512 : offset * 2) {
    unsigned char buf[8] = {};
    in.seekg(static_cast<std::streamoff>(offset));
    if (!in.read(reinterpret_cast<char*>(buf), 8)) return false;
    if (std::memcmp(buf, kSignature, 8) == 0) return true;
  }
  return false;
}

bool set_private_flag(hid_t fapl, const char* name) {
  hbool_t yes = true;
  if (H5Pexist(fapl, name) > 0) return H5Pset(fapl, name, &yes) >= 0;
  return H5Pinsert2(fapl, name, sizeof(hbool_t), &yes, nullptr, nullptr, nullptr, nullptr,
                    nullptr, nullptr) >= 0;
}

// Returns the file id, or throws with every attempt's reason.
// Evict-on-close as the writer opens its files (run_log.cpp): HDF5 refuses a second open of a
// file within one process with another value (a reader of a live log beside its writer).
hid_t open_log_file(const std::string& path) {
  Id base(H5Pcreate(H5P_FILE_ACCESS));
  if (base.ok()) H5Pset_evict_on_close(base.get(), true);
  const hid_t access = base.ok() ? base.get() : H5P_DEFAULT;
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, access);
  if (f >= 0) return f;
  const std::string plain = take_hdf5_error();
  f = H5Fopen(path.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, access);
  if (f >= 0) return f;
  take_hdf5_error();
  Id fapl(H5Pcreate(H5P_FILE_ACCESS));
  if (fapl.ok()) H5Pset_evict_on_close(fapl.get(), true);
  if (fapl.ok() && set_private_flag(fapl.get(), "skip_eof_check") &&
      set_private_flag(fapl.get(), "clear_status_flags")) {
    f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
    if (f >= 0) return f;
  }
  const std::string recovery = take_hdf5_error();
  throw RunLogError("run log '" + path + "': HDF5 cannot open it: " + plain +
                    (recovery.empty() || recovery == plain ? ""
                                                           : " (recovery open: " + recovery + ")"));
}

std::string read_string(hid_t attr, hid_t type) {
  if (H5Tis_variable_str(type) > 0) {
    Id mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type));
    char* value = nullptr;
    if (H5Aread(attr, mem.get(), &value) < 0) return {};
    std::string s = value != nullptr ? value : "";
    H5free_memory(value);
    return s;
  }
  const std::size_t size = H5Tget_size(type);
  std::string s(size, '\0');
  Id mem(H5Tcopy(type));
  if (size == 0 || H5Aread(attr, mem.get(), s.data()) < 0) return {};
  const auto end = s.find('\0');
  if (end != std::string::npos) s.resize(end);
  if (H5Tget_strpad(type) == H5T_STR_SPACEPAD) {
    while (!s.empty() && s.back() == ' ') s.pop_back();
  }
  return s;
}

struct AttributeSink {
  std::map<std::string, std::string>* strings;
  std::map<std::string, double>* numbers;
};

herr_t collect_attribute(hid_t location, const char* name, const H5A_info_t*, void* client) {
  auto* sink = static_cast<AttributeSink*>(client);
  Id attr(H5Aopen(location, name, H5P_DEFAULT));
  if (!attr.ok()) return 0;
  Id type(H5Aget_type(attr.get()));
  Id space(H5Aget_space(attr.get()));
  if (!type.ok() || !space.ok()) return 0;
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls == H5T_STRING) {
    (*sink->strings)[name] = read_string(attr.get(), type.get());
  } else if ((cls == H5T_INTEGER || cls == H5T_FLOAT) &&
             H5Sget_simple_extent_npoints(space.get()) == 1) {
    double value = 0.0;
    if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value) >= 0) (*sink->numbers)[name] = value;
  }
  return 0;
}

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* client) {
  static_cast<std::vector<std::string>*>(client)->push_back(name);
  return 0;
}

struct DatasetRead {
  std::vector<double> values;  // row-major rows x cols
  std::size_t rows = 0;
  std::size_t cols = 1;
  int rank = 1;
  bool single_precision = false;  // stored as float32
  std::string unit;
};

// Leading rows whose bytes lie inside the file (the file is shorter than HDF5's EOA).
std::size_t rows_inside_file(hid_t ds, hid_t space, std::size_t extent_rows, std::size_t row_bytes,
                             std::uintmax_t file_size) {
  Id dcpl(H5Dget_create_plist(ds));
  if (!dcpl.ok()) return 0;
  if (H5Pget_layout(dcpl.get()) != H5D_CHUNKED) {
    const haddr_t offset = H5Dget_offset(ds);
    if (offset == HADDR_UNDEF || offset >= file_size || row_bytes == 0) return 0;
    return std::min<std::size_t>(extent_rows, (file_size - offset) / row_bytes);
  }
  hsize_t chunk_dims[2] = {0, 0};
  if (H5Pget_chunk(dcpl.get(), 2, chunk_dims) < 1 || chunk_dims[0] == 0) return 0;
  const std::size_t chunk_rows = chunk_dims[0];
  const bool filtered = H5Pget_nfilters(dcpl.get()) > 0;
  hsize_t n_chunks = 0;
  if (H5Dget_num_chunks(ds, space, &n_chunks) < 0) return 0;
  std::vector<std::pair<std::size_t, std::size_t>> available;  // (first row, rows in file)
  for (hsize_t i = 0; i < n_chunks; ++i) {
    hsize_t offset[2] = {0, 0};
    unsigned mask = 0;
    haddr_t address = HADDR_UNDEF;
    hsize_t size = 0;
    if (H5Dget_chunk_info(ds, space, i, offset, &mask, &address, &size) < 0) return 0;
    std::size_t rows = 0;
    if (address != HADDR_UNDEF && address < file_size) {
      const std::uintmax_t bytes = std::min<std::uintmax_t>(size, file_size - address);
      if (bytes == size) {
        rows = chunk_rows;
      } else if (!filtered && row_bytes > 0) {
        rows = static_cast<std::size_t>(bytes / row_bytes);
      }
    }
    available.emplace_back(static_cast<std::size_t>(offset[0]), rows);
  }
  std::sort(available.begin(), available.end());
  std::size_t valid = 0;
  for (const auto& [first, rows] : available) {
    if (first != valid) break;  // a chunk never written: fill values
    valid = first + std::min(rows, chunk_rows);
    if (rows < chunk_rows) break;
  }
  return std::min(valid, extent_rows);
}

// Reads rows [0, rows) (converted to mem_type, `element` bytes each); on an HDF5 error reads
// block by block and keeps the leading blocks that read. Returns the rows read; `problem` gets
// the first error.
std::size_t read_rows(hid_t ds, int rank, std::size_t rows, std::size_t cols,
                               hid_t mem_type, std::size_t element,
                               std::vector<unsigned char>& raw, std::string& problem) {
  raw.assign(rows * cols * element, 0);
  if (rows == 0) return 0;
  auto read_block = [&](std::size_t first, std::size_t count) {
    Id file_space(H5Dget_space(ds));
    const hsize_t offset[2] = {first, 0};
    const hsize_t dims[2] = {count, cols};
    Id memory_space(H5Screate_simple(rank, dims, nullptr));
    return file_space.ok() && memory_space.ok() &&
           H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, offset, nullptr, dims,
                               nullptr) >= 0 &&
           H5Dread(ds, mem_type, memory_space.get(), file_space.get(), H5P_DEFAULT,
                   raw.data() + first * cols * element) >= 0;
  };
  if (read_block(0, rows)) return rows;
  problem = take_hdf5_error();
  // Block by block (one chunk length at a time), keeping what reads.
  std::size_t block = 1024;
  Id dcpl(H5Dget_create_plist(ds));
  hsize_t chunk_dims[2] = {0, 0};
  if (dcpl.ok() && H5Pget_layout(dcpl.get()) == H5D_CHUNKED &&
      H5Pget_chunk(dcpl.get(), 2, chunk_dims) >= 1 && chunk_dims[0] > 0) {
    block = chunk_dims[0];
  }
  std::size_t done = 0;
  while (done < rows) {
    const std::size_t count = std::min(block, rows - done);
    if (!read_block(done, count)) {
      take_hdf5_error();
      break;
    }
    done += count;
  }
  return done;
}

std::string format_shape(int rank, const hsize_t* dims) {
  return rank == 1 ? "[" + std::to_string(dims[0]) + "]"
                   : "[" + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) + "]";
}

struct DatasetResult {
  bool ok = false;
  DatasetRead data;
};

// One dataset. Throws RunLogError for a structural problem (wrong rank, columns or type);
// returns ok=false with a warning when the data cannot be read.
DatasetResult read_dataset(hid_t file, const std::string& path, const std::string& name,
                           const LogField* field, int n_joints, int n_ee, bool truncated,
                           std::uintmax_t file_size, bool trim_fill,
                           std::vector<std::string>& warnings) {
  const std::string where = "run log '" + path + "': dataset '" + name + "'";
  DatasetResult result;
  Id ds(H5Dopen2(file, name.c_str(), H5P_DEFAULT));
  if (!ds.ok()) {
    warnings.push_back(where + " cannot be opened: " + take_hdf5_error());
    return result;
  }
  Id space(H5Dget_space(ds.get()));
  Id type(H5Dget_type(ds.get()));
  if (!space.ok() || !type.ok()) {
    warnings.push_back(where + " cannot be inspected: " + take_hdf5_error());
    return result;
  }
  const int rank = H5Sget_simple_extent_ndims(space.get());
  hsize_t dims[2] = {0, 1};
  if (rank < 1 || rank > 2) {
    if (field != nullptr) {
      throw RunLogError(where + " has rank " + std::to_string(rank) + ", expected " +
                        (field->columns == 1 ? "1" : "2"));
    }
    return result;  // not a table-like dataset: skipped
  }
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) {
    if (field != nullptr) throw RunLogError(where + " is not numeric");
    return result;
  }
  if (field != nullptr) {
    const int want_rank = field->columns == 1 ? 1 : 2;
    const hsize_t want_cols = static_cast<hsize_t>(log_field_columns(*field, n_joints, n_ee));
    if (rank != want_rank || (rank == 2 && dims[1] != want_cols)) {
      throw RunLogError(where + " has shape " + format_shape(rank, dims) + ", expected " +
                        (want_rank == 1 ? std::string("[N]")
                                        : "[N x " + std::to_string(want_cols) + "]") +
                        (field->columns == 0 ? " (n_joints = " + std::to_string(n_joints) + ")"
                         : log_field_per_end_effector(*field)
                             ? " (n_end_effectors = " + std::to_string(n_ee) + ")"
                                             : ""));
    }
  }
  DatasetRead& d = result.data;
  d.rank = rank;
  d.cols = rank == 2 ? static_cast<std::size_t>(dims[1]) : 1;
  const std::size_t extent = static_cast<std::size_t>(dims[0]);
  const bool integer = cls == H5T_INTEGER;
  const bool unsigned_int = integer && H5Tget_sign(type.get()) == H5T_SGN_NONE;
  const std::size_t int_size = integer ? H5Tget_size(type.get()) : 0;
  const hid_t mem_type = integer ? (unsigned_int ? H5T_NATIVE_UINT64 : H5T_NATIVE_INT64)
                                 : H5T_NATIVE_DOUBLE;
  const std::size_t element = 8;
  d.single_precision = !integer && H5Tget_size(type.get()) == 4;

  std::size_t rows = extent;
  if (truncated) {
    rows = rows_inside_file(ds.get(), space.get(), extent, d.cols * H5Tget_size(type.get()),
                            file_size);
    if (rows < extent) {
      warnings.push_back(where + ": " + std::to_string(extent - rows) + " of " +
                         std::to_string(extent) + " rows lie beyond the end of the file");
    }
  }
  std::vector<unsigned char> raw;
  std::string problem;
  std::size_t read = read_rows(ds.get(), rank, rows, d.cols, mem_type, element, raw,
                                        problem);
  if (read < rows) {
    warnings.push_back(where + ": only " + std::to_string(read) + " of " + std::to_string(rows) +
                       " rows could be read" + (problem.empty() ? "" : " (" + problem + ")"));
  }
  raw.resize(read * d.cols * element);

  // Rows extended but never written (the writer died mid-batch) hold the fill value.
  if (trim_fill && read > 0) {
    auto row_is_fill = [&](std::size_t r) {
      for (std::size_t c = 0; c < d.cols; ++c) {
        const unsigned char* p = raw.data() + (r * d.cols + c) * element;
        if (integer) {
          std::uint64_t v = 0;
          std::memcpy(&v, p, 8);
          const std::uint64_t fill = int_size >= 8 ? std::numeric_limits<std::uint64_t>::max()
                                                   : (std::uint64_t{1} << (8 * int_size)) - 1;
          if (!unsigned_int || v != fill) return false;
        } else {
          double v = 0.0;
          std::memcpy(&v, p, 8);
          if (!std::isnan(v)) return false;
        }
      }
      return true;
    };
    std::size_t keep = read;
    while (keep > 0 && row_is_fill(keep - 1)) --keep;
    if (keep < read) {
      warnings.push_back(where + ": " + std::to_string(read - keep) +
                         " trailing rows were never written (fill values), dropped");
      read = keep;
    }
  }

  d.rows = read;
  d.values.resize(read * d.cols);
  for (std::size_t i = 0; i < read * d.cols; ++i) {
    const unsigned char* p = raw.data() + i * element;
    if (!integer) {
      std::memcpy(&d.values[i], p, 8);
    } else if (unsigned_int) {
      std::uint64_t v = 0;
      std::memcpy(&v, p, 8);
      d.values[i] = static_cast<double>(v);
    } else {
      std::int64_t v = 0;
      std::memcpy(&v, p, 8);
      d.values[i] = static_cast<double>(v);
    }
  }

  if (H5Aexists(ds.get(), "unit") > 0) {
    Id attr(H5Aopen(ds.get(), "unit", H5P_DEFAULT));
    Id attr_type(attr.ok() ? H5Aget_type(attr.get()) : -1);
    if (attr_type.ok() && H5Tget_class(attr_type.get()) == H5T_STRING) {
      d.unit = read_string(attr.get(), attr_type.get());
    }
  }
  take_hdf5_error();
  result.ok = true;
  return result;
}

// ---- CSV ----

// Shortest round-trip form; a value stored as float32 in the shortest form that reads back as
// that float (0.001, not 0.0010000000474974513).
void append_number(std::string& out, double v, bool single_precision = false) {
  char buf[64];
  const auto [end, ec] = single_precision
                             ? std::to_chars(buf, buf + sizeof buf, static_cast<float>(v))
                             : std::to_chars(buf, buf + sizeof buf, v);
  if (ec == std::errc()) out.append(buf, end);
}

std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void write_text_file(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot create '" + file.string() + "'");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.flush();
  if (!out) throw std::runtime_error("cannot write '" + file.string() + "'");
}

struct CsvColumn {
  std::string header;
  bool single_precision = false;
  const double* scalar = nullptr;       // scalars: values[row]
  const Eigen::MatrixXd* array = nullptr;  // arrays: (row, col)
  Eigen::Index col = 0;
};

}  // namespace

// ---- RunLog ----

const std::vector<double>& RunLog::scalar(const std::string& name) const {
  const auto it = scalars.find(name);
  if (it == scalars.end()) {
    throw RunLogError("run log '" + path + "': dataset '" + name + "' is not a 1-D dataset " +
                      (arrays.count(name) ? "(it is 2-D)" : "of this log"));
  }
  return it->second;
}

const Eigen::MatrixXd& RunLog::array(const std::string& name) const {
  const auto it = arrays.find(name);
  if (it == arrays.end()) {
    throw RunLogError("run log '" + path + "': dataset '" + name + "' is not a 2-D dataset " +
                      (scalars.count(name) ? "(it is 1-D)" : "of this log"));
  }
  return it->second;
}

RunLog read_run_log(const std::string& path, const std::vector<std::string>& datasets) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {
    throw RunLogError("run log '" + path + "': cannot be accessed: " + ec.message());
  }
  if (ec || !fs::exists(status)) {
    throw RunLogError("run log '" + path + "': no such file");
  }
  if (fs::is_directory(status)) {
    throw RunLogError("run log '" + path + "': is a directory, not a file");
  }
  const std::uintmax_t file_size = fs::file_size(path, ec);
  if (ec) throw RunLogError("run log '" + path + "': cannot read its size: " + ec.message());
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw RunLogError("run log '" + path + "': cannot be opened for reading");
  }
  if (!has_hdf5_signature(path, file_size)) {
    throw RunLogError("run log '" + path + "': not an HDF5 file (no HDF5 signature" +
                      (file_size == 0 ? ", the file is empty)" : ")"));
  }

  detail::Hdf5QuietScope quiet;
  Id file(open_log_file(path));

  RunLog log;
  log.path = path;
  haddr_t eoa = HADDR_UNDEF;
  if (H5Fget_eoa(file.get(), &eoa) >= 0 && eoa != HADDR_UNDEF && eoa > file_size) {
    log.truncated = true;
    log.warnings.push_back("run log '" + path + "' is truncated: " + std::to_string(file_size) +
                           " bytes of " + std::to_string(eoa));
  }
  take_hdf5_error();

  AttributeSink sink{&log.strings, &log.numbers};
  hsize_t index = 0;
  if (H5Aiterate2(file.get(), H5_INDEX_NAME, H5_ITER_INC, &index, collect_attribute, &sink) < 0) {
    log.warnings.push_back("run log '" + path + "': not every root attribute could be read: " +
                           take_hdf5_error());
  }
  const auto format = log.strings.find("format");
  if (format == log.strings.end() || format->second != "spacehil-run-log") {
    throw RunLogError("run log '" + path +
                      "': an HDF5 file, but not a spacehil run log (no root attribute "
                      "format = \"spacehil-run-log\")");
  }
  if (log.numbers.count("format_version") && log.numbers["format_version"] > 1) {
    log.warnings.push_back("run log '" + path + "': format_version " +
                           std::to_string(static_cast<int>(log.numbers["format_version"])) +
                           " is newer than this reader (1)");
  }
  const double n = log.numbers.count("n_joints") ? log.numbers["n_joints"] : -1.0;
  if (!(n >= 1 && n <= kMaxJoints) || n != std::floor(n)) {
    throw RunLogError("run log '" + path + "': root attribute n_joints is missing or not in [1, " +
                      std::to_string(kMaxJoints) + "]");
  }
  log.n_joints = static_cast<int>(n);
  if (const auto e = log.numbers.find("n_end_effectors"); e != log.numbers.end()) {
    if (!(e->second >= 1 && e->second <= kMaxEndEffectors) || e->second != std::floor(e->second))
      throw RunLogError("run log '" + path + "': root attribute n_end_effectors is not in [1, " +
                        std::to_string(kMaxEndEffectors) + "]");
    log.n_end_effectors = static_cast<int>(e->second);
  }
  if (const auto e = log.strings.find("end_effectors"); e != log.strings.end()) {
    std::size_t start = 0;
    while (start <= e->second.size()) {
      const std::size_t comma = std::min(e->second.find(',', start), e->second.size());
      log.end_effectors.push_back(e->second.substr(start, comma - start));
      start = comma + 1;
    }
  }
  if (log.n_end_effectors > 1 &&
      log.end_effectors.size() != static_cast<std::size_t>(log.n_end_effectors))
    throw RunLogError("run log '" + path + "': root attribute end_effectors names " +
                      std::to_string(log.end_effectors.size()) + " end effectors, n_end_effectors " +
                      "says " + std::to_string(log.n_end_effectors));
  if (log.strings.count("scenario_name")) log.scenario_name = log.strings["scenario_name"];
  if (log.strings.count("scenario_yaml")) log.scenario_yaml = log.strings["scenario_yaml"];
  for (const auto& [key, value] : log.numbers) {
    if (key.rfind("summary_", 0) == 0) log.summary[key.substr(8)] = value;
  }
  const bool closed = log.numbers.count("complete") && log.numbers["complete"] == 1.0;
  if (!closed) {
    log.warnings.push_back("run log '" + path +
                           "' was not closed by its writer (complete != 1): the run crashed, was "
                           "killed or is still running; it holds the records up to the last "
                           "flush");
  }

  if (const auto d = log.numbers.find("dropped_count"); d != log.numbers.end() && d->second > 0) {
    log.warnings.push_back("run log '" + path + "': " +
                           std::to_string(static_cast<std::uint64_t>(d->second)) +
                           " records were dropped, not logged (the writer fell behind a loop that "
                           "does not wait for it): `cycle` has gaps");
  }

  // Every LogRecord field of this system must be there.
  for (const LogField& f : log_fields()) {
    if (!log_field_present(f, log.n_end_effectors)) continue;
    const htri_t exists = H5Lexists(file.get(), f.name, H5P_DEFAULT);
    if (exists <= 0) {
      take_hdf5_error();
      throw RunLogError("run log '" + path + "': dataset '" + f.name + "' is missing");
    }
  }
  std::vector<std::string> names;
  hsize_t link_index = 0;
  if (H5Literate(file.get(), H5_INDEX_NAME, H5_ITER_INC, &link_index, collect_name, &names) < 0) {
    log.warnings.push_back("run log '" + path + "': not every dataset name could be listed: " +
                           take_hdf5_error());
  }
  for (const LogField& f : log_fields()) {
    if (log_field_present(f, log.n_end_effectors) &&
        std::find(names.begin(), names.end(), f.name) == names.end())
      names.push_back(f.name);
  }

  if (!datasets.empty())
    std::erase_if(names, [&](const std::string& name) {
      return std::find(datasets.begin(), datasets.end(), name) == datasets.end();
    });

  const bool trim_fill = !closed;
  std::map<std::string, DatasetRead> read;
  for (const std::string& name : names) {
    // (H5Oopen + H5Iget_type rather than H5Oget_info*, whose signature differs between 1.10
    // and 1.12+.)
    const hid_t object = H5Oopen(file.get(), name.c_str(), H5P_DEFAULT);
    if (object < 0) {
      const std::string why = take_hdf5_error();
      if (find_log_field(name) != nullptr) {
        log.warnings.push_back("run log '" + path + "': dataset '" + name +
                               "' cannot be opened: " + why);
      }
      continue;
    }
    const bool is_dataset = H5Iget_type(object) == H5I_DATASET;
    H5Oclose(object);
    if (!is_dataset) continue;
    DatasetResult r = read_dataset(file.get(), path, name, find_log_field(name), log.n_joints,
                                   log.n_end_effectors, log.truncated, file_size, trim_fill, log.warnings);
    if (r.ok) read[name] = std::move(r.data);
  }
  if (read.empty()) {
    throw RunLogError("run log '" + path + "': no dataset could be read" +
                      (log.warnings.empty() ? "" : " (" + log.warnings.back() + ")"));
  }

  // One common length.
  std::size_t common = std::numeric_limits<std::size_t>::max();
  std::size_t longest = 0;
  for (const auto& [name, d] : read) {
    common = std::min(common, d.rows);
    longest = std::max(longest, d.rows);
  }
  if (common != longest) {
    log.warnings.push_back("run log '" + path + "': datasets hold " + std::to_string(common) +
                           " to " + std::to_string(longest) + " rows; all cut to " +
                           std::to_string(common));
  }
  log.records = common;
  for (auto& [name, d] : read) {
    log.units[name] = d.unit;
    if (d.single_precision) log.single_precision.insert(name);
    if (d.rank == 1) {
      log.scalars[name].assign(d.values.begin(), d.values.begin() + static_cast<long>(common));
    } else {
      using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
      log.arrays[name] = Eigen::Map<const RowMajor>(d.values.data(), static_cast<Eigen::Index>(common),
                                                   static_cast<Eigen::Index>(d.cols));
    }
  }

  bool all_fields = true;
  for (const LogField& f : log_fields())
    all_fields = all_fields && (!log_field_present(f, log.n_end_effectors) || read.count(f.name) ||
                                (!datasets.empty() && std::find(datasets.begin(), datasets.end(), f.name) == datasets.end()));
  const bool counts_match =
      log.numbers.count("record_count") && log.numbers["record_count"] == double(common) &&
      common == longest;
  if (closed && !counts_match) {
    log.warnings.push_back(
        "run log '" + path + "': record_count = " +
        (log.numbers.count("record_count")
             ? std::to_string(static_cast<std::uint64_t>(log.numbers["record_count"]))
             : std::string("(missing)")) +
        " but " + std::to_string(common) + " rows were read");
  }
  log.complete = closed && !log.truncated && all_fields && counts_match;
  return log;
}

// ---- CSV export ----

std::vector<std::string> csv_group_names() {
  return {"timing", "joints", "satellite", "end_effector", "control"};
}

void export_csv(const RunLog& log, const std::string& dir) {
  const fs::path out_dir(dir);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    throw std::runtime_error("cannot create directory '" + dir + "'" +
                             (ec ? ": " + ec.message() : ""));
  }
  const auto rows = static_cast<std::size_t>(log.records);
  const LogField* t_field = find_log_field("t");
  for (const std::string& group : csv_group_names()) {
    std::vector<CsvColumn> columns;
    auto add_field = [&](const LogField& f) {
      const std::string unit_all = f.unit;
      if (f.columns == 1) {
        const auto it = log.scalars.find(f.name);
        if (it == log.scalars.end()) return;
        columns.push_back({std::string(f.name) + " [" + unit_all + "]",
                           log.single_precision.count(f.name) > 0, it->second.data(), nullptr,
                           0});
      } else {
        const auto it = log.arrays.find(f.name);
        if (it == log.arrays.end()) return;
        const auto labels =
            log_field_column_labels(f, static_cast<int>(it->second.cols()), log.end_effectors);
        for (Eigen::Index c = 0; c < it->second.cols(); ++c) {
          const std::string label = static_cast<std::size_t>(c) < labels.size()
                                        ? labels[static_cast<std::size_t>(c)]
                                        : std::to_string(c + 1);
          columns.push_back({std::string(f.name) + "_" + label + " [" +
                                 log_field_column_unit(f, static_cast<int>(c)) + "]",
                             log.single_precision.count(f.name) > 0, nullptr, &it->second, c});
        }
      }
    };
    if (group != "timing" && t_field != nullptr) add_field(*t_field);
    for (const LogField& f : log_fields()) {
      if (group == f.group) add_field(f);
    }
    const fs::path file = out_dir / (group + ".csv");
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot create '" + file.string() + "'");
    std::string buf;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      buf += (c == 0 ? "" : ",") + columns[c].header;
    }
    buf += '\n';
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t c = 0; c < columns.size(); ++c) {
        if (c != 0) buf += ',';
        const CsvColumn& col = columns[c];
        append_number(buf,
                      col.scalar != nullptr ? col.scalar[r]
                                            : (*col.array)(static_cast<Eigen::Index>(r), col.col),
                      col.single_precision);
      }
      buf += '\n';
      if (buf.size() > (1u << 20)) {
        out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
        buf.clear();
      }
    }
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
    out.flush();
    if (!out) throw std::runtime_error("cannot write '" + file.string() + "'");
  }

  write_text_file(out_dir / "scenario.yaml", log.scenario_yaml);

  std::string attrs = "name,value\n";
  std::set<std::string> names;
  for (const auto& [k, v] : log.strings) names.insert(k);
  for (const auto& [k, v] : log.numbers) names.insert(k);
  for (const std::string& k : names) {
    if (k == "scenario_yaml") continue;
    attrs += csv_quote(k) + ",";
    if (const auto s = log.strings.find(k); s != log.strings.end()) {
      attrs += csv_quote(s->second);
    } else {
      append_number(attrs, log.numbers.at(k));
    }
    attrs += '\n';
  }
  attrs += "records_read," + std::to_string(log.records) + "\n";
  attrs += std::string("complete_read,") + (log.complete ? "1" : "0") + "\n";
  write_text_file(out_dir / "attributes.csv", attrs);
}

}  // namespace spacehil::io
