// _ogskel: the C++ side of the `ogskel` Python package (pybind11). The
// Python modules (ogskel/__init__.py, skeleton.py, client.py) wrap it; this
// file only moves arrays between numpy and the core, formats and option
// table, and turns absl::Status errors into Python exceptions with the
// core's message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <string>
#include <vector>

#include "ogskel/core/skeletonize.h"
#include "ogskel/formats/local_frame.h"
#include "ogskel/formats/point_cloud_io.h"
#include "ogskel/formats/skeleton_io.h"
#include "ogskel/options/option_table.h"

namespace py = pybind11;

namespace ogskel::python {
namespace {

using Float32Array = py::array_t<float, py::array::c_style>;
using Float64Array = py::array_t<double, py::array::c_style>;

// Raise: InvalidArgument -> ValueError, NotFound -> FileNotFoundError,
// PermissionDenied -> PermissionError, Cancelled -> ogskel.CancelledError's
// base (KeyboardInterrupt would be wrong), others -> RuntimeError; the
// message is the status' message.
[[noreturn]] void Raise(const absl::Status& status) {
  const std::string message(status.message());
  switch (status.code()) {
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kOutOfRange: throw py::value_error(message);
    case absl::StatusCode::kNotFound: {
      PyErr_SetString(PyExc_FileNotFoundError, message.c_str());
      throw py::error_already_set();
    }
    case absl::StatusCode::kPermissionDenied: {
      PyErr_SetString(PyExc_PermissionError, message.c_str());
      throw py::error_already_set();
    }
    case absl::StatusCode::kUnimplemented: {
      PyErr_SetString(PyExc_NotImplementedError, message.c_str());
      throw py::error_already_set();
    }
    default: throw std::runtime_error(message);
  }
}

// Options from Python keywords: each name must be in the table (else
// TypeError, as for any unexpected keyword), each value of its type (else
// ValueError naming it), and the whole set passes the core's ValidateOptions.
SkeletonizeOptions OptionsFrom(const py::dict& kwargs) {
  SkeletonizeOptions options;
  for (const auto& [key, given] : kwargs) {
    const std::string name = py::cast<std::string>(key);
    // numpy scalars (np.float64(2.0), np.bool_) as their Python values.
    py::object value = py::reinterpret_borrow<py::object>(given);
    if (!py::isinstance<py::bool_>(value) && !py::isinstance<py::int_>(value) &&
        !py::isinstance<py::float_>(value) && !py::isinstance<py::str>(value) &&
        py::hasattr(value, "item")) {
      value = value.attr("item")();
    }
    const options::OptionInfo* info = options::FindOption(name);
    if (info == nullptr || name.find('-') != std::string::npos) {
      throw py::type_error("skeletonize() got an unexpected keyword argument '" + name + "'");
    }
    options::OptionValue v;
    if (py::isinstance<py::bool_>(value)) {
      v = py::cast<bool>(value);
    } else if (py::isinstance<py::int_>(value)) {
      v = py::cast<std::int64_t>(value);
    } else if (py::isinstance<py::float_>(value)) {
      v = py::cast<double>(value);
    } else if (py::isinstance<py::str>(value)) {
      v = py::cast<std::string>(value);
    } else {
      throw py::type_error(name + ": expected a bool, int, float or str, got " +
                           py::cast<std::string>(py::str(value.get_type())));
    }
    if (absl::Status s = options::SetValue(*info, v, &options); !s.ok()) {
      throw py::value_error(name + ": " + std::string(s.message()));
    }
  }
  // The core's validation; its message starts with the option's name, which
  // is the keyword's.
  if (absl::Status s = ValidateOptions(options); !s.ok()) Raise(s);
  return options;
}

// NonDefault: the options that differ from the defaults, by JobOptions field
// name (the Client sets exactly those; unset = the default on the server).
py::dict NonDefault(const SkeletonizeOptions& options) {
  py::dict out;
  for (const options::OptionInfo& info : options::OptionTable()) {
    if (options::IsDefault(info, options)) continue;
    const options::OptionValue v = options::GetValue(info, options);
    py::object value;
    if (const auto* b = std::get_if<bool>(&v)) value = py::bool_(*b);
    else if (const auto* i = std::get_if<std::int64_t>(&v)) value = py::int_(*i);
    else if (const auto* d = std::get_if<double>(&v)) value = py::float_(*d);
    else value = py::str(std::get<std::string>(v));
    out[py::str(std::string(options::ProtoFieldName(info)))] = value;
  }
  return out;
}

void CheckShape(const py::array& points) {
  if (points.ndim() != 2 || points.shape(1) != 3) {
    throw py::value_error("points must be an (N, 3) array, got shape " +
                          py::cast<std::string>(py::str(points.attr("shape"))));
  }
}

// The arrays of a skeleton, positions in the input's coordinates.
py::dict ToDict(const Skeleton& sk) {
  const py::ssize_t n = static_cast<py::ssize_t>(sk.nodes.size());
  Float64Array nodes({n, py::ssize_t{3}}), radius(n), weight(n);
  auto pn = nodes.mutable_unchecked<2>();
  auto pr = radius.mutable_unchecked<1>();
  auto pw = weight.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const SkeletonNode& node = sk.nodes[static_cast<std::size_t>(i)];
    for (py::ssize_t a = 0; a < 3; ++a) pn(i, a) = node.position[static_cast<std::size_t>(a)];
    pr(i) = node.radius;
    pw(i) = node.weight;
  }
  const py::ssize_t m = static_cast<py::ssize_t>(sk.edges.size());
  py::array_t<std::uint32_t> edges({m, py::ssize_t{2}});
  auto pe = edges.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < m; ++i) {
    pe(i, 0) = sk.edges[static_cast<std::size_t>(i)][0];
    pe(i, 1) = sk.edges[static_cast<std::size_t>(i)][1];
  }
  py::dict out;
  out["nodes"] = nodes;
  out["edges"] = edges;
  out["radius"] = radius;
  out["weight"] = weight;
  if (!sk.point_labels.empty()) {
    py::array_t<std::int64_t> labels(static_cast<py::ssize_t>(sk.point_labels.size()));
    auto pl = labels.mutable_unchecked<1>();
    for (std::size_t i = 0; i < sk.point_labels.size(); ++i) {
      pl(static_cast<py::ssize_t>(i)) =
          sk.point_labels[i] == Skeleton::kNoNode ? -1 : std::int64_t{sk.point_labels[i]};
    }
    out["labels"] = labels;
  } else {
    out["labels"] = py::none();
  }
  const SkeletonStats& s = sk.stats;
  py::dict stats;
  stats["points"] = s.points;
  stats["stray_points"] = s.stray_points;
  stats["max_points_per_leaf"] = s.max_points_per_leaf;
  stats["octree_depth"] = s.octree_depth;
  stats["leaves"] = s.leaves;
  stats["graph_vertices"] = s.graph_vertices;
  stats["graph_edges"] = s.graph_edges;
  stats["candidate_edges"] = s.candidate_edges;
  stats["reduced_vertices"] = s.reduced_vertices;
  stats["reduced_edges"] = s.reduced_edges;
  stats["e_merges"] = s.e_merges;
  stats["v_merges"] = s.v_merges;
  stats["skeleton_nodes"] = s.skeleton_nodes;
  stats["skeleton_edges"] = s.skeleton_edges;
  stats["components"] = s.components;
  stats["cycles"] = s.cycles;
  stats["seconds_total"] = s.seconds_total;
  out["stats"] = stats;
  return out;
}

// Localize: float32 C-contiguous input is used as it is (origin 0, no
// copy); float64 (or anything else numeric) is made relative to
// io::ChooseOrigin in double precision, as the file readers do.
struct LocalPoints {
  Float32Array array;  // keeps the storage alive
  io::Origin origin{0, 0, 0};
};

LocalPoints Localize(const py::array& points) {
  CheckShape(points);
  LocalPoints out;
  if (py::isinstance<Float32Array>(points) && (points.flags() & py::array::c_style)) {
    out.array = py::reinterpret_borrow<Float32Array>(points);
    return out;
  }
  Float64Array wide = Float64Array::ensure(points);
  if (!wide) throw py::value_error("points must be a numeric (N, 3) array");
  const py::ssize_t n = wide.shape(0);
  out.array = Float32Array({n, py::ssize_t{3}});
  out.origin = io::LocalizeDoubles(wide.data(), static_cast<std::size_t>(n), out.array.mutable_data());
  return out;
}

py::dict Skeletonize(const py::array& points, const py::dict& kwargs) {
  const SkeletonizeOptions options = OptionsFrom(kwargs);
  LocalPoints local = Localize(points);
  const PointCloudView view{local.array.data(), static_cast<std::size_t>(local.array.shape(0))};
  absl::StatusOr<Skeleton> sk;
  {
    py::gil_scoped_release release;  // the storage is kept alive by `local`
    sk = skeletonize(view, options);
    if (sk.ok()) io::AddOrigin(local.origin, &*sk);
  }
  if (!sk.ok()) Raise(sk.status());
  return ToDict(*sk);
}

Skeleton FromArrays(const Float64Array& nodes, const py::array_t<std::int64_t>& edges,
                    const Float64Array& radius, const Float64Array& weight) {
  CheckShape(nodes);
  const py::ssize_t n = nodes.shape(0);
  if (radius.ndim() != 1 || radius.shape(0) != n || weight.ndim() != 1 || weight.shape(0) != n) {
    throw py::value_error("radius and weight must hold one value per node");
  }
  if (edges.ndim() != 2 || edges.shape(1) != 2) throw py::value_error("edges must be an (M, 2) array");
  Skeleton sk;
  sk.nodes.resize(static_cast<std::size_t>(n));
  auto pn = nodes.unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    SkeletonNode& node = sk.nodes[static_cast<std::size_t>(i)];
    node.position = {pn(i, 0), pn(i, 1), pn(i, 2)};
    node.radius = radius.at(i);
    node.weight = weight.at(i);
  }
  auto pe = edges.unchecked<2>();
  for (py::ssize_t i = 0; i < edges.shape(0); ++i) {
    if (pe(i, 0) < 0 || pe(i, 1) < 0 || pe(i, 0) >= n || pe(i, 1) >= n) {
      throw py::value_error("edge " + std::to_string(i) + " names a node that does not exist");
    }
    sk.edges.push_back({static_cast<std::uint32_t>(pe(i, 0)), static_cast<std::uint32_t>(pe(i, 1))});
  }
  return sk;
}

}  // namespace
}  // namespace ogskel::python

PYBIND11_MODULE(_ogskel, m) {
  using namespace ogskel;
  using namespace ogskel::python;
  m.doc() = "C++ core of the ogskel package (Octree-graph curve skeletons)";

  m.def("skeletonize", &Skeletonize, py::arg("points"), py::arg("options"),
        "Skeleton arrays of an (N, 3) float32 (no copy) or float64 array; releases the GIL.");

  m.def(
      "localize",
      [](const py::array& points) {
        LocalPoints local = Localize(points);
        return py::make_tuple(local.array, py::make_tuple(local.origin[0], local.origin[1], local.origin[2]));
      },
      py::arg("points"), "(float32 points relative to the origin, origin) as the readers choose it");

  m.def(
      "job_options",
      [](const py::dict& kwargs) { return NonDefault(OptionsFrom(kwargs)); },
      py::arg("options"),
      "Validates keyword options and returns the non-default ones by JobOptions field name.");

  m.def(
      "option_table",
      [] {
        py::list out;
        const SkeletonizeOptions defaults;
        for (const options::OptionInfo& info : options::OptionTable()) {
          const char* type = "float";
          switch (info.type) {
            case options::OptionType::kBool: type = "bool"; break;
            case options::OptionType::kUint32:
            case options::OptionType::kInt: type = "int"; break;
            case options::OptionType::kDouble: type = "float"; break;
          }
          py::dict d;
          d["name"] = std::string(info.name);
          d["type"] = type;
          d["doc"] = std::string(info.doc);
          d["path"] = std::string(info.path);
          d["proto_name"] = std::string(options::ProtoFieldName(info));
          d["default"] = options::FormatValue(info, defaults);
          out.append(d);
        }
        return out;
      },
      "Every SkeletonizeOptions field: name, path, type, doc, proto_name, default (as text).");

  m.def(
      "read_points",
      [](const std::string& path) {
        absl::StatusOr<io::PointCloud> cloud;
        {
          py::gil_scoped_release release;
          cloud = io::ReadPointCloud(path);
        }
        if (!cloud.ok()) Raise(cloud.status());
        const py::ssize_t n = static_cast<py::ssize_t>(cloud->size());
        Float64Array out({n, py::ssize_t{3}});
        double* dst = out.mutable_data();
        for (std::size_t i = 0; i < cloud->xyz.size(); ++i) {
          dst[i] = io::FromLocal(cloud->xyz[i], cloud->origin[i % 3]);
        }
        return out;
      },
      py::arg("path"), "The points of a PLY, XYZ, PCD or LAS file as (N, 3) float64.");

  m.def(
      "write_skeleton",
      [](const std::string& path, const Float64Array& nodes, const py::array_t<std::int64_t>& edges,
         const Float64Array& radius, const Float64Array& weight, const std::string& format) {
        Skeleton sk = FromArrays(nodes, edges, radius, weight);
        absl::StatusOr<io::SkeletonFormat> f = io::ParseSkeletonFormat(format);
        if (!f.ok()) Raise(f.status());
        if (absl::Status s = io::WriteSkeleton(path, sk, *f); !s.ok()) Raise(s);
      },
      py::arg("path"), py::arg("nodes"), py::arg("edges"), py::arg("radius"), py::arg("weight"),
      py::arg("format") = "auto");

  m.def(
      "read_skeleton",
      [](const std::string& path) {
        absl::StatusOr<Skeleton> sk = io::ReadSkeleton(path);
        if (!sk.ok()) Raise(sk.status());
        return ToDict(*sk);
      },
      py::arg("path"));
}
