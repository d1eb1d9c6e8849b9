#pragma once
// The project's one wrapper of the NetCDF C library: every NetCDF file the project reads or writes
// (restarts, cells.nc, gridded forcing, GSHHG coastlines, trajectory files, the SLP analysis, the
// assimilation's outputs) goes through these classes, and netcdf_file.cc is the only source that
// calls the library. Two things follow from that:
//  - every call into the library holds the process-wide lock (netcdf_lock.h) for the call, so a
//    file may stay open for a whole run (cells.nc) while other threads use other files;
//  - every failure throws netcdf::Error naming the file, the variable or attribute and what was
//    being done, with NetCDF's own reason ("<context><path>: writing variable 'x': NetCDF: ...").
//
// Why not Debian's netCDF-C++4 (libnetcdf-c++4-dev 4.3.1): it predates NetCDF-C 4.9 and so has
// no BitRound quantisation (the SLP analysis uses it), its exceptions name the source line of the
// C++ binding instead of the file and variable, and its objects call the library from
// constructors and destructors without the lock, so the project would still need a wrapper
// around it, plus a dependency.
//
// Handles (Group, Variable) are small values that refer to their File, which must outlive them;
// a File cannot be copied or moved.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace seaice::netcdf {

// NetCDF's external types; the values are NetCDF's nc_type codes (checked in netcdf_file.cc). A
// type this enum does not name (unsigned, compound, ...) comes back with its code all the same.
enum class Type : int {
  kByte = 1,
  kChar = 2,
  kShort = 3,
  kInt = 4,
  kFloat = 5,
  kDouble = 6,
  kInt64 = 10,
  kString = 12,
};

enum class Mode {
  kRead,           // an existing file, read only
  kWrite,          // an existing file, to change or extend
  kCreate,         // a new NetCDF-4 file, replacing any file of that name
  kCreateClassic,  // a new classic (CDF-1) file, replacing any file of that name
};

enum class Format { kClassic, k64BitOffset, kCdf5, kNetcdf4, kNetcdf4Classic, kOther };

// Length of an unlimited dimension (NetCDF's NC_UNLIMITED). A dimension defined with length 0 is
// unlimited: NetCDF has no fixed dimension of length 0.
inline constexpr std::size_t kUnlimited = 0;

// NetCDF's default fill values (NC_FILL_FLOAT, NC_FILL_DOUBLE): what an unwritten value reads as.
inline constexpr float kDefaultFillFloat = 9.9692099683868690e+36f;
inline constexpr double kDefaultFillDouble = 9.9692099683868690e+36;

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class File;
class Group;

struct Dimension {
  int id = -1;
  std::string name;
  std::size_t length = 0;  // when looked up or defined
};

struct Compression {
  bool shuffle = false;
  int level = 0;  // deflate level, 0: not deflated
};

struct AttributeInfo {
  Type type;
  std::size_t length;  // values (characters for text)
};

// Something that carries attributes: a variable, or a group (its global attributes).
class AttributeHolder {
 public:
  // Text (NC_CHAR, or a single NC_STRING); trailing NULs are dropped. nullopt when absent or not
  // text.
  std::optional<std::string> text(const std::string& name) const;
  // Numbers converted to double; empty when absent or text.
  std::vector<double> numbers(const std::string& name) const;
  // nullopt when absent.
  std::optional<AttributeInfo> attribute(const std::string& name) const;
  // The values of a numeric attribute converted to T (NetCDF's conversion; exact when the stored
  // type is T's); throws when absent. T: signed char, short, int, long, long long, float, double.
  template <class T>
  std::vector<T> values(const std::string& name) const;

  void putText(const std::string& name, const std::string& value) const;
  // Stored in T's own NetCDF type (double -> NC_DOUBLE, int -> NC_INT, std::int64_t -> NC_INT64).
  template <class T>
  void put(const std::string& name, const T& value) const {
    putValues(name, &value, 1);
  }
  template <class T>
  void put(const std::string& name, const std::vector<T>& values) const {
    putValues(name, values.data(), values.size());
  }
  void remove(const std::string& name) const;
  std::vector<std::string> attributeNames() const;  // in file order
  // Copies attribute `name` as it is (type and values) onto `destination`.
  void copyAttribute(const std::string& name, const AttributeHolder& destination) const;

  // Throws Error("<context><path>: <what>").
  [[noreturn]] void fail(const std::string& what) const;

 protected:
  // Throws Error("<context><path>: <what>: <NetCDF's reason>") when status is an error.
  void check(int status, const std::string& what) const;
  AttributeHolder(const File* file, int group, int id) : file_(file), group_(group), id_(id) {}
  // "attribute 'units' of variable 'cells/x'" or "attribute 'title'" (global).
  std::string describeAttribute(const std::string& name) const;
  virtual std::string label() const = 0;
  ~AttributeHolder() = default;
  AttributeHolder(const AttributeHolder&) = default;
  AttributeHolder& operator=(const AttributeHolder&) = default;

  template <class T>
  void putValues(const std::string& name, const T* values, std::size_t count) const;

  const File* file_;
  int group_;  // NetCDF id of the group
  int id_;     // NetCDF id of the variable, NC_GLOBAL for a group
};

class Variable : public AttributeHolder {
 public:
  const std::string& name() const { return name_; }
  Type type() const;
  std::vector<Dimension> dimensions() const;  // in order, slowest varying first
  std::size_t size() const;                   // values in the whole variable
  std::size_t length() const;                 // of a 1-D variable; throws when not 1-D

  // --- definition (before File::endDefinitions) ---
  void setChunking(const std::vector<std::size_t>& chunk) const;
  void setDeflate(bool shuffle, int level) const;
  template <class T>
  void setFill(const T& value) const;         // the fill value (T the variable's type)
  void setQuantize(int mantissa_bits) const;  // BitRound, lossy
  // The chunk cache of the variable while the file is open (bytes, hash slots, preemption 0..1).
  void setChunkCache(std::size_t bytes, std::size_t slots, float preemption) const;
  Compression compression() const;
  std::vector<std::size_t> chunks() const;  // empty when the variable is not chunked
  // Defines a copy of this variable (attributes and data) in `destination`, whose file is in
  // define mode and holds dimensions of the same names.
  void copyTo(const Group& destination) const;

  // --- data ---
  // The whole variable; values.size() must equal size() (nothing is written when both are 0).
  template <class T>
  void write(const std::vector<T>& values) const;
  // A hyperslab; nothing is written when a count is 0.
  template <class T>
  void write(const std::vector<std::size_t>& start, const std::vector<std::size_t>& count,
             const T* values) const;
  // A hyperslab of values already in the variable's own type (a table of columns of mixed types).
  void writeRaw(const std::vector<std::size_t>& start, const std::vector<std::size_t>& count,
                const void* values) const;
  void writeStrings(const std::vector<std::string>& values) const;  // whole variable
  template <class T>
  std::vector<T> read() const;  // whole variable, converted to T
  // The whole variable as doubles, values equal to its _FillValue (CF's missing data) as NaN.
  std::vector<double> readMissingAsNaN() const;
  template <class T>
  void read(const std::vector<std::size_t>& start, const std::vector<std::size_t>& count,
            T* values) const;
  std::vector<std::string> readStrings() const;  // whole NC_STRING variable

 private:
  friend class Group;
  Variable(const File* file, int group, int id, std::string name, std::string label)
      : AttributeHolder(file, group, id), name_(std::move(name)), label_(std::move(label)) {}
  std::string label() const override { return "variable '" + label_ + "'"; }

  std::string name_;
  std::string label_;  // group path and name, for messages
};

class Group : public AttributeHolder {
 public:
  const std::string& name() const { return path_; }  // "" for the root group

  Group defineGroup(const std::string& name) const;
  std::optional<Group> group(const std::string& name) const;
  std::vector<Group> groups() const;

  Dimension defineDimension(const std::string& name, std::size_t length) const;
  std::optional<Dimension> dimension(const std::string& name) const;
  std::vector<Dimension> dimensions() const;  // of this group, not its parents
  std::vector<Dimension> unlimitedDimensions() const;

  Variable defineVariable(const std::string& name, Type type,
                          const std::vector<Dimension>& dimensions) const;
  std::optional<Variable> variable(const std::string& name) const;
  // Throws "missing variable '<name>'".
  Variable requireVariable(const std::string& name) const;
  std::vector<Variable> variables() const;

 protected:
  friend class File;
  friend class Variable;  // copyTo
  Group(const File* file, int id, std::string path)
      : AttributeHolder(file, id, -1), path_(std::move(path)) {}
  std::string label() const override { return path_.empty() ? "" : "group '" + path_ + "'"; }
  std::string qualified(const std::string& name) const {
    return path_.empty() ? name : path_ + "/" + name;
  }
  Variable makeVariable(int id, const std::string& name) const {
    return Variable(file_, group_, id, name, qualified(name));
  }

  std::string path_;
};

// An open NetCDF file and its root group. Errors read "<context><path>: ...": `context` names the
// reader or writer ("restart file ", "gridded field: ", ...).
class File : public Group {
 public:
  File(const std::string& path, Mode mode, std::string context = "");
  ~File();  // closes a file still open, ignoring errors (an error is already on its way)
  File(const File&) = delete;
  File& operator=(const File&) = delete;

  const std::string& path() const { return file_path_; }
  const std::string& context() const { return context_; }
  Format format() const;
  // Bytes per value of a type.
  std::size_t typeSize(Type type) const;

  // New chunks are not pre-filled with the fill value (every value will be written).
  void setNoFill() const;
  void endDefinitions() const;
  void redefine() const;  // back into define mode (an existing file)
  void close();           // throws when the library reports an error (data may be lost)

 private:
  std::string file_path_;
  std::string context_;
};

}  // namespace seaice::netcdf
