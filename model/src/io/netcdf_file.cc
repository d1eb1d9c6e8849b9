// The only source of the project that calls the NetCDF C library (netcdf_file.h says why). Each
// function holds the process-wide lock (netcdf_lock.h) for its calls into the library.
#include "seaice/model/io/netcdf_file.h"

#include <netcdf.h>

#include <limits>
#include <type_traits>

#include "seaice/model/io/netcdf_lock.h"

namespace seaice::netcdf {

static_assert(
    static_cast<int>(Type::kByte) == NC_BYTE && static_cast<int>(Type::kChar) == NC_CHAR &&
    static_cast<int>(Type::kShort) == NC_SHORT && static_cast<int>(Type::kInt) == NC_INT &&
    static_cast<int>(Type::kFloat) == NC_FLOAT && static_cast<int>(Type::kDouble) == NC_DOUBLE &&
    static_cast<int>(Type::kInt64) == NC_INT64 && static_cast<int>(Type::kString) == NC_STRING);
static_assert(kUnlimited == NC_UNLIMITED);
static_assert(kDefaultFillFloat == NC_FILL_FLOAT && kDefaultFillDouble == NC_FILL_DOUBLE);

namespace {

// The NetCDF type that stores a T as it is.
template <class T>
constexpr nc_type typeOf() {
  if constexpr (std::is_same_v<T, signed char>) return NC_BYTE;
  if constexpr (std::is_same_v<T, short>) return NC_SHORT;
  if constexpr (std::is_same_v<T, int>) return NC_INT;
  if constexpr (std::is_same_v<T, long> || std::is_same_v<T, long long>) {
    static_assert(sizeof(T) == 8);
    return NC_INT64;
  }
  if constexpr (std::is_same_v<T, float>) return NC_FLOAT;
  if constexpr (std::is_same_v<T, double>) return NC_DOUBLE;
}

// NetCDF's typed functions, by T (each converts between T and the variable's type).
template <class T>
int putVar(int nc, int var, const T* values) {
  if constexpr (std::is_same_v<T, signed char>) return nc_put_var_schar(nc, var, values);
  if constexpr (std::is_same_v<T, short>) return nc_put_var_short(nc, var, values);
  if constexpr (std::is_same_v<T, int>) return nc_put_var_int(nc, var, values);
  if constexpr (std::is_same_v<T, long>) return nc_put_var_long(nc, var, values);
  if constexpr (std::is_same_v<T, long long>) return nc_put_var_longlong(nc, var, values);
  if constexpr (std::is_same_v<T, float>) return nc_put_var_float(nc, var, values);
  if constexpr (std::is_same_v<T, double>) return nc_put_var_double(nc, var, values);
}
template <class T>
int putVara(int nc, int var, const std::size_t* start, const std::size_t* count, const T* values) {
  if constexpr (std::is_same_v<T, signed char>)
    return nc_put_vara_schar(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, short>) return nc_put_vara_short(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, int>) return nc_put_vara_int(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, long>) return nc_put_vara_long(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, long long>)
    return nc_put_vara_longlong(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, float>) return nc_put_vara_float(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, double>) return nc_put_vara_double(nc, var, start, count, values);
}
template <class T>
int getVar(int nc, int var, T* values) {
  if constexpr (std::is_same_v<T, signed char>) return nc_get_var_schar(nc, var, values);
  if constexpr (std::is_same_v<T, short>) return nc_get_var_short(nc, var, values);
  if constexpr (std::is_same_v<T, int>) return nc_get_var_int(nc, var, values);
  if constexpr (std::is_same_v<T, long>) return nc_get_var_long(nc, var, values);
  if constexpr (std::is_same_v<T, long long>) return nc_get_var_longlong(nc, var, values);
  if constexpr (std::is_same_v<T, float>) return nc_get_var_float(nc, var, values);
  if constexpr (std::is_same_v<T, double>) return nc_get_var_double(nc, var, values);
}
template <class T>
int getVara(int nc, int var, const std::size_t* start, const std::size_t* count, T* values) {
  if constexpr (std::is_same_v<T, signed char>)
    return nc_get_vara_schar(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, short>) return nc_get_vara_short(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, int>) return nc_get_vara_int(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, long>) return nc_get_vara_long(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, long long>)
    return nc_get_vara_longlong(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, float>) return nc_get_vara_float(nc, var, start, count, values);
  if constexpr (std::is_same_v<T, double>) return nc_get_vara_double(nc, var, start, count, values);
}
template <class T>
int putAtt(int nc, int var, const char* name, std::size_t n, const T* values) {
  constexpr nc_type type = typeOf<T>();
  if constexpr (std::is_same_v<T, signed char>)
    return nc_put_att_schar(nc, var, name, type, n, values);
  if constexpr (std::is_same_v<T, short>) return nc_put_att_short(nc, var, name, type, n, values);
  if constexpr (std::is_same_v<T, int>) return nc_put_att_int(nc, var, name, type, n, values);
  if constexpr (std::is_same_v<T, long>) return nc_put_att_long(nc, var, name, type, n, values);
  if constexpr (std::is_same_v<T, long long>)
    return nc_put_att_longlong(nc, var, name, type, n, values);
  if constexpr (std::is_same_v<T, float>) return nc_put_att_float(nc, var, name, type, n, values);
  if constexpr (std::is_same_v<T, double>) return nc_put_att_double(nc, var, name, type, n, values);
}
template <class T>
int getAtt(int nc, int var, const char* name, T* values) {
  if constexpr (std::is_same_v<T, signed char>) return nc_get_att_schar(nc, var, name, values);
  if constexpr (std::is_same_v<T, short>) return nc_get_att_short(nc, var, name, values);
  if constexpr (std::is_same_v<T, int>) return nc_get_att_int(nc, var, name, values);
  if constexpr (std::is_same_v<T, long>) return nc_get_att_long(nc, var, name, values);
  if constexpr (std::is_same_v<T, long long>) return nc_get_att_longlong(nc, var, name, values);
  if constexpr (std::is_same_v<T, float>) return nc_get_att_float(nc, var, name, values);
  if constexpr (std::is_same_v<T, double>) return nc_get_att_double(nc, var, name, values);
}

bool anyZero(const std::vector<std::size_t>& count) {
  for (std::size_t c : count)
    if (c == 0) return true;
  return false;
}

}  // namespace

// --- AttributeHolder ---

void AttributeHolder::fail(const std::string& what) const {
  throw Error(file_->context() + file_->path() + ": " + what);
}

void AttributeHolder::check(int status, const std::string& what) const {
  if (status != NC_NOERR) fail(what + ": " + nc_strerror(status));
}

std::string AttributeHolder::describeAttribute(const std::string& name) const {
  const std::string owner = label();
  return "attribute '" + name + "'" + (owner.empty() ? "" : " of " + owner);
}

std::optional<AttributeInfo> AttributeHolder::attribute(const std::string& name) const {
  const NetcdfLock lock;
  nc_type type;
  std::size_t length;
  if (nc_inq_att(group_, id_, name.c_str(), &type, &length) != NC_NOERR) return std::nullopt;
  return AttributeInfo{static_cast<Type>(type), length};
}

std::optional<std::string> AttributeHolder::text(const std::string& name) const {
  const NetcdfLock lock;
  const auto info = attribute(name);
  if (!info) return std::nullopt;
  if (info->type == Type::kChar) {
    std::string value(info->length, '\0');
    if (info->length > 0)
      check(nc_get_att_text(group_, id_, name.c_str(), value.data()),
            "reading " + describeAttribute(name));
    while (!value.empty() && value.back() == '\0') value.pop_back();
    return value;
  }
  if (info->type == Type::kString && info->length == 1) {
    char* value = nullptr;
    check(nc_get_att_string(group_, id_, name.c_str(), &value),
          "reading " + describeAttribute(name));
    std::string result = value ? value : "";
    nc_free_string(1, &value);
    return result;
  }
  return std::nullopt;
}

std::vector<double> AttributeHolder::numbers(const std::string& name) const {
  const NetcdfLock lock;
  const auto info = attribute(name);
  if (!info || info->type == Type::kChar || info->type == Type::kString) return {};
  std::vector<double> values(info->length);
  if (!values.empty())
    check(nc_get_att_double(group_, id_, name.c_str(), values.data()),
          "reading " + describeAttribute(name));
  return values;
}

template <class T>
std::vector<T> AttributeHolder::values(const std::string& name) const {
  const NetcdfLock lock;
  const auto info = attribute(name);
  if (!info) fail("missing " + describeAttribute(name));
  if (info->type == Type::kChar || info->type == Type::kString)
    fail(describeAttribute(name) + " is text, not a number");
  std::vector<T> values(info->length);
  if (!values.empty())
    check(getAtt(group_, id_, name.c_str(), values.data()), "reading " + describeAttribute(name));
  return values;
}

void AttributeHolder::putText(const std::string& name, const std::string& value) const {
  const NetcdfLock lock;
  check(nc_put_att_text(group_, id_, name.c_str(), value.size(), value.data()),
        "writing " + describeAttribute(name));
}

template <class T>
void AttributeHolder::putValues(const std::string& name, const T* values, std::size_t count) const {
  const NetcdfLock lock;
  check(putAtt(group_, id_, name.c_str(), count, values), "writing " + describeAttribute(name));
}

void AttributeHolder::remove(const std::string& name) const {
  const NetcdfLock lock;
  check(nc_del_att(group_, id_, name.c_str()), "deleting " + describeAttribute(name));
}

std::vector<std::string> AttributeHolder::attributeNames() const {
  const NetcdfLock lock;
  int count = 0;
  const std::string owner = label().empty() ? "the global attributes" : label();
  if (id_ == NC_GLOBAL) {
    check(nc_inq_natts(group_, &count), "listing the attributes of " + owner);
  } else {
    check(nc_inq_varnatts(group_, id_, &count), "listing the attributes of " + owner);
  }
  std::vector<std::string> names;
  for (int a = 0; a < count; ++a) {
    char name[NC_MAX_NAME + 1];
    check(nc_inq_attname(group_, id_, a, name), "listing the attributes of " + owner);
    names.emplace_back(name);
  }
  return names;
}

void AttributeHolder::copyAttribute(const std::string& name,
                                    const AttributeHolder& destination) const {
  const NetcdfLock lock;
  check(nc_copy_att(group_, id_, name.c_str(), destination.group_, destination.id_),
        "copying " + describeAttribute(name) + " to " + destination.file_->path());
}

// --- Variable ---

Compression Variable::compression() const {
  const NetcdfLock lock;
  int shuffle = 0, deflate = 0, level = 0;
  check(nc_inq_var_deflate(group_, id_, &shuffle, &deflate, &level),
        "reading the compression of " + label());
  return {shuffle != 0, deflate != 0 ? level : 0};
}

std::vector<std::size_t> Variable::chunks() const {
  const NetcdfLock lock;
  std::vector<std::size_t> chunk(dimensions().size());
  int storage = 0;
  check(nc_inq_var_chunking(group_, id_, &storage, chunk.data()),
        "reading the chunking of " + label());
  if (storage != NC_CHUNKED) return {};
  return chunk;
}

void Variable::copyTo(const Group& destination) const {
  const NetcdfLock lock;
  check(nc_copy_var(group_, id_, destination.group_), "copying " + label());
}

Type Variable::type() const {
  const NetcdfLock lock;
  nc_type type;
  check(nc_inq_vartype(group_, id_, &type), "reading the type of " + label());
  return static_cast<Type>(type);
}

std::vector<Dimension> Variable::dimensions() const {
  const NetcdfLock lock;
  int rank = 0;
  check(nc_inq_varndims(group_, id_, &rank), "reading the rank of " + label());
  std::vector<int> ids(rank);
  if (rank > 0)
    check(nc_inq_vardimid(group_, id_, ids.data()), "reading the dimensions of " + label());
  std::vector<Dimension> dimensions;
  for (int id : ids) {
    char name[NC_MAX_NAME + 1];
    std::size_t length = 0;
    check(nc_inq_dim(group_, id, name, &length), "reading the dimensions of " + label());
    dimensions.push_back({id, name, length});
  }
  return dimensions;
}

std::size_t Variable::size() const {
  std::size_t size = 1;
  for (const Dimension& d : dimensions()) size *= d.length;
  return size;
}

std::size_t Variable::length() const {
  const std::vector<Dimension> shape = dimensions();
  if (shape.size() != 1) fail(label() + " is not 1-D");
  return shape[0].length;
}

void Variable::setChunking(const std::vector<std::size_t>& chunk) const {
  const NetcdfLock lock;
  check(nc_def_var_chunking(group_, id_, NC_CHUNKED, chunk.data()),
        "setting the chunking of " + label());
}

void Variable::setDeflate(bool shuffle, int level) const {
  const NetcdfLock lock;
  check(nc_def_var_deflate(group_, id_, shuffle ? 1 : 0, 1, level),
        "setting the compression of " + label());
}

template <class T>
void Variable::setFill(const T& value) const {
  const NetcdfLock lock;
  check(nc_def_var_fill(group_, id_, NC_FILL, &value), "setting the fill value of " + label());
}

void Variable::setQuantize(int mantissa_bits) const {
  const NetcdfLock lock;
  check(nc_def_var_quantize(group_, id_, NC_QUANTIZE_BITROUND, mantissa_bits),
        "setting the quantisation of " + label());
}

void Variable::setChunkCache(std::size_t bytes, std::size_t slots, float preemption) const {
  const NetcdfLock lock;
  check(nc_set_var_chunk_cache(group_, id_, bytes, slots, preemption),
        "setting the chunk cache of " + label());
}

template <class T>
void Variable::write(const std::vector<T>& values) const {
  const NetcdfLock lock;
  const std::size_t expected = size();
  if (values.size() != expected)
    fail("writing " + label() + ": " + std::to_string(values.size()) + " values for " +
         std::to_string(expected));
  if (values.empty()) return;
  check(putVar(group_, id_, values.data()), "writing " + label());
}

template <class T>
void Variable::write(const std::vector<std::size_t>& start, const std::vector<std::size_t>& count,
                     const T* values) const {
  if (anyZero(count)) return;
  const NetcdfLock lock;
  check(putVara(group_, id_, start.data(), count.data(), values), "writing " + label());
}

void Variable::writeRaw(const std::vector<std::size_t>& start,
                        const std::vector<std::size_t>& count, const void* values) const {
  if (anyZero(count)) return;
  const NetcdfLock lock;
  check(nc_put_vara(group_, id_, start.data(), count.data(), values), "writing " + label());
}

void Variable::writeStrings(const std::vector<std::string>& values) const {
  const NetcdfLock lock;
  const std::size_t expected = size();
  if (values.size() != expected)
    fail("writing " + label() + ": " + std::to_string(values.size()) + " strings for " +
         std::to_string(expected));
  if (values.empty()) return;
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const std::string& value : values) pointers.push_back(value.c_str());
  check(nc_put_var_string(group_, id_, pointers.data()), "writing " + label());
}

template <class T>
std::vector<T> Variable::read() const {
  const NetcdfLock lock;
  std::vector<T> values(size());
  if (!values.empty()) check(getVar(group_, id_, values.data()), "reading " + label());
  return values;
}

template <class T>
void Variable::read(const std::vector<std::size_t>& start, const std::vector<std::size_t>& count,
                    T* values) const {
  if (anyZero(count)) return;
  const NetcdfLock lock;
  check(getVara(group_, id_, start.data(), count.data(), values), "reading " + label());
}

std::vector<double> Variable::readMissingAsNaN() const {
  std::vector<double> values = read<double>();
  const std::vector<double> fill = numbers("_FillValue");
  if (!fill.empty())
    for (double& v : values)
      if (v == fill[0]) v = std::numeric_limits<double>::quiet_NaN();
  return values;
}

std::vector<std::string> Variable::readStrings() const {
  const NetcdfLock lock;
  std::vector<char*> pointers(size(), nullptr);
  if (pointers.empty()) return {};
  check(nc_get_var_string(group_, id_, pointers.data()), "reading " + label());
  std::vector<std::string> values;
  values.reserve(pointers.size());
  for (char* p : pointers) values.emplace_back(p ? p : "");
  nc_free_string(pointers.size(), pointers.data());
  return values;
}

// --- Group ---

Group Group::defineGroup(const std::string& name) const {
  const NetcdfLock lock;
  int id;
  check(nc_def_grp(group_, name.c_str(), &id), "defining group '" + qualified(name) + "'");
  return Group(file_, id, qualified(name));
}

std::optional<Group> Group::group(const std::string& name) const {
  const NetcdfLock lock;
  int id;
  if (nc_inq_ncid(group_, name.c_str(), &id) != NC_NOERR) return std::nullopt;
  return Group(file_, id, qualified(name));
}

std::vector<Group> Group::groups() const {
  const NetcdfLock lock;
  int count = 0;
  check(nc_inq_grps(group_, &count, nullptr), "listing the groups");
  std::vector<int> ids(count);
  if (count > 0) check(nc_inq_grps(group_, &count, ids.data()), "listing the groups");
  std::vector<Group> groups;
  for (int id : ids) {
    char name[NC_MAX_NAME + 1];
    check(nc_inq_grpname(id, name), "listing the groups");
    groups.push_back(Group(file_, id, qualified(name)));
  }
  return groups;
}

Dimension Group::defineDimension(const std::string& name, std::size_t length) const {
  const NetcdfLock lock;
  int id;
  check(nc_def_dim(group_, name.c_str(), length, &id),
        "defining dimension '" + qualified(name) + "'");
  return {id, name, length};
}

std::optional<Dimension> Group::dimension(const std::string& name) const {
  const NetcdfLock lock;
  int id;
  if (nc_inq_dimid(group_, name.c_str(), &id) != NC_NOERR) return std::nullopt;
  std::size_t length = 0;
  check(nc_inq_dimlen(group_, id, &length), "reading dimension '" + qualified(name) + "'");
  return Dimension{id, name, length};
}

std::vector<Dimension> Group::dimensions() const {
  const NetcdfLock lock;
  int count = 0;
  check(nc_inq_dimids(group_, &count, nullptr, 0), "listing the dimensions");
  std::vector<int> ids(count);
  if (count > 0) check(nc_inq_dimids(group_, &count, ids.data(), 0), "listing the dimensions");
  std::vector<Dimension> dimensions;
  for (int id : ids) {
    char name[NC_MAX_NAME + 1];
    std::size_t length = 0;
    check(nc_inq_dim(group_, id, name, &length), "listing the dimensions");
    dimensions.push_back({id, name, length});
  }
  return dimensions;
}

std::vector<Dimension> Group::unlimitedDimensions() const {
  const NetcdfLock lock;
  int count = 0;
  check(nc_inq_unlimdims(group_, &count, nullptr), "listing the unlimited dimensions");
  std::vector<int> ids(count);
  if (count > 0)
    check(nc_inq_unlimdims(group_, &count, ids.data()), "listing the unlimited dimensions");
  std::vector<Dimension> dimensions;
  for (int id : ids) {
    char name[NC_MAX_NAME + 1];
    std::size_t length = 0;
    check(nc_inq_dim(group_, id, name, &length), "listing the unlimited dimensions");
    dimensions.push_back({id, name, length});
  }
  return dimensions;
}

Variable Group::defineVariable(const std::string& name, Type type,
                               const std::vector<Dimension>& dimensions) const {
  const NetcdfLock lock;
  std::vector<int> ids;
  for (const Dimension& d : dimensions) ids.push_back(d.id);
  int id;
  check(nc_def_var(group_, name.c_str(), static_cast<nc_type>(type), static_cast<int>(ids.size()),
                   ids.empty() ? nullptr : ids.data(), &id),
        "defining variable '" + qualified(name) + "'");
  return makeVariable(id, name);
}

std::optional<Variable> Group::variable(const std::string& name) const {
  const NetcdfLock lock;
  int id;
  if (nc_inq_varid(group_, name.c_str(), &id) != NC_NOERR) return std::nullopt;
  return makeVariable(id, name);
}

Variable Group::requireVariable(const std::string& name) const {
  auto found = variable(name);
  if (!found) fail("missing variable '" + qualified(name) + "'");
  return *found;
}

std::vector<Variable> Group::variables() const {
  const NetcdfLock lock;
  int count = 0;
  check(nc_inq_varids(group_, &count, nullptr), "listing the variables");
  std::vector<int> ids(count);
  if (count > 0) check(nc_inq_varids(group_, &count, ids.data()), "listing the variables");
  std::vector<Variable> variables;
  for (int id : ids) {
    char name[NC_MAX_NAME + 1];
    check(nc_inq_varname(group_, id, name), "listing the variables");
    variables.push_back(makeVariable(id, name));
  }
  return variables;
}

// --- File ---

File::File(const std::string& path, Mode mode, std::string context)
    : Group(this, -1, ""), file_path_(path), context_(std::move(context)) {
  const NetcdfLock lock;
  int id = -1;
  if (mode == Mode::kRead || mode == Mode::kWrite) {
    check(nc_open(path.c_str(), mode == Mode::kRead ? NC_NOWRITE : NC_WRITE, &id), "cannot open");
  } else {
    const int format = mode == Mode::kCreate ? NC_NETCDF4 : 0;  // 0: classic (CDF-1)
    check(nc_create(path.c_str(), format | NC_CLOBBER, &id), "cannot create");
  }
  group_ = id;
}

File::~File() {
  const NetcdfLock lock;
  if (group_ >= 0) nc_close(group_);
}

Format File::format() const {
  const NetcdfLock lock;
  int format = 0;
  check(nc_inq_format(group_, &format), "reading the format");
  if (format == NC_FORMAT_CLASSIC) return Format::kClassic;
  if (format == NC_FORMAT_64BIT_OFFSET) return Format::k64BitOffset;
  if (format == NC_FORMAT_CDF5) return Format::kCdf5;
  if (format == NC_FORMAT_NETCDF4) return Format::kNetcdf4;
  if (format == NC_FORMAT_NETCDF4_CLASSIC) return Format::kNetcdf4Classic;
  return Format::kOther;
}

std::size_t File::typeSize(Type type) const {
  const NetcdfLock lock;
  std::size_t size = 0;
  check(nc_inq_type(group_, static_cast<nc_type>(type), nullptr, &size), "reading a type size");
  return size;
}

void File::setNoFill() const {
  const NetcdfLock lock;
  int old_mode;
  check(nc_set_fill(group_, NC_NOFILL, &old_mode), "setting no-fill mode");
}

void File::endDefinitions() const {
  const NetcdfLock lock;
  check(nc_enddef(group_), "ending definitions");
}

void File::redefine() const {
  const NetcdfLock lock;
  check(nc_redef(group_), "entering define mode");
}

void File::close() {
  const NetcdfLock lock;
  if (group_ < 0) return;
  const int status = nc_close(group_);
  group_ = -1;
  check(status, "closing");
}

// The element types the templates serve.
#define SEAICE_NETCDF_INSTANTIATE(T)                                                            \
  template std::vector<T> AttributeHolder::values<T>(const std::string&) const;                 \
  template void AttributeHolder::putValues<T>(const std::string&, const T*, std::size_t) const; \
  template void Variable::setFill<T>(const T&) const;                                           \
  template void Variable::write<T>(const std::vector<T>&) const;                                \
  template void Variable::write<T>(const std::vector<std::size_t>&,                             \
                                   const std::vector<std::size_t>&, const T*) const;            \
  template std::vector<T> Variable::read<T>() const;                                            \
  template void Variable::read<T>(const std::vector<std::size_t>&,                              \
                                  const std::vector<std::size_t>&, T*) const;
SEAICE_NETCDF_INSTANTIATE(signed char)
SEAICE_NETCDF_INSTANTIATE(short)
SEAICE_NETCDF_INSTANTIATE(int)
SEAICE_NETCDF_INSTANTIATE(long)
SEAICE_NETCDF_INSTANTIATE(long long)
SEAICE_NETCDF_INSTANTIATE(float)
SEAICE_NETCDF_INSTANTIATE(double)
#undef SEAICE_NETCDF_INSTANTIATE

}  // namespace seaice::netcdf
