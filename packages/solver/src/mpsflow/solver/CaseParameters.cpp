#include "mpsflow/solver/CaseParameters.hpp"

#include <cerrno>
#include <climits>
#include <cstdlib>

#include <Teuchos_Array.hpp>
#include <Teuchos_StandardParameterEntryValidators.hpp>
#include <Teuchos_XMLParameterListHelpers.hpp>
#include <Teuchos_StrUtils.hpp>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "mpsflow/operators/Scheme.hpp"
#include "mpsflow/pressure/LinearSolver.hpp"
#include "mpsflow/scene/Scene.hpp"

namespace mpsflow {

using Teuchos::ParameterList;
using Teuchos::RCP;
using Teuchos::rcp;

namespace {
RCP<Teuchos::EnhancedNumberValidator<double>> range(double lo, double hi) {
  return rcp(new Teuchos::EnhancedNumberValidator<double>(lo, hi));
}
}  // namespace

RCP<const ParameterList> parallel_valid_parameters() {
  static RCP<ParameterList> v;
  if (!v.is_null()) return v;
  v = rcp(new ParameterList("Parallel"));
  v->set("Repartition Imbalance", 1.1,
         "cut space anew (Zoltan2 multi-jagged) when the weighted particle count of the busiest rank exceeds this "
         "times the mean; checked every step",
         range(1.0, 100.0));
  v->set("Fluid Weight", 1.0, "partition weight of a fluid particle (a PPE unknown)", range(1e-6, 1e6));
  v->set("Solid Weight", 0.2, "partition weight of a wall or dummy particle (never an unknown of its own)",
         range(0.0, 1e6));
  v->set("Cut Tolerance", 1.02, "Zoltan2's imbalance tolerance of each cut", range(1.0, 10.0));
  return v;
}

RCP<const ParameterList> time_valid_parameters() {
  static RCP<ParameterList> v;
  if (!v.is_null()) return v;
  v = rcp(new ParameterList("Time"));
  v->set("Control", "fixed", "fixed dt, or dt = min(Maximum Time Step, Courant Number d0 / max|u|)",
         rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("fixed", "courant"))));
  v->set("Time Step", 1.0e-3, "dt [s] when Control = fixed", range(1e-9, 10.0));
  v->set("Courant Number", 0.2, "C of the Courant limit", range(1e-3, 1.0));
  v->set("Maximum Time Step", 1.0e-3, "upper bound of dt [s] when Control = courant", range(1e-9, 10.0));
  v->set("Minimum Time Step", 0.0,
         "Control = courant: a dt below this stops the run as a blow-up (velocities out of bounds); 0: never",
         range(0.0, 10.0));
  v->set("Maximum Fluid Speed", 0.0,
         "a fluid particle with neighbours faster than this [m/s] stops the run as a blow-up (a pressure kick); "
         "0: no limit", range(0.0, 1e6));
  v->set("End Time", 0.3, "t at which the run stops [s]", range(0.0, 1e6));
  v->set("Maximum Steps", -1, "stop after this many steps (-1: no limit)");
  return v;
}

RCP<const ParameterList> output_valid_parameters() {
  static RCP<ParameterList> v;
  if (!v.is_null()) return v;
  v = rcp(new ParameterList("Output"));
  v->set("Directory", "out/run", "where the run writes (created if missing)");
  v->set("Snapshot Interval", 0.05, "time between particle snapshots [s]; 0: first and last only", range(0.0, 1e6));
  v->set("Progress Interval", 5.0, "wall seconds between progress lines", range(0.0, 1e6));
  v->set("Checkpoint Interval", 0.0,
         "simulated time between checkpoints [s] (Directory/checkpoints/checkpoint-STEP.h5, restart with mpsflow "
         "--restart FILE); 0: only the final state, which every run writes, failed or not",
         range(0.0, 1e6));
  v->set("Checkpoint Wall Interval", 0.0, "wall-clock minutes between checkpoints; 0: none by wall time",
         range(0.0, 1e6));
  v->set("Energy Budget", false,
         "energy.csv: the fluid's kinetic and potential energy every step and the work of the step's pressure "
         "force, whole and its antisymmetric pair part (doc/theory.md); costs one more gradient a step");
  v->set("Checkpoints Kept", 3, "the newest this many checkpoints stay on disk, older ones are removed",
         rcp(new Teuchos::EnhancedNumberValidator<int>(1, 1000000)));
  return v;
}

RCP<const ParameterList> probe_valid_parameters() {
  static RCP<ParameterList> v;
  if (!v.is_null()) return v;
  v = rcp(new ParameterList("Probe"));
  v->set("Type", "pressure-point",
         "pressure-point: kernel-weighted mean pressure of the sampled particles within Radius of Position; "
         "water-height: first z above the floor along the vertical line through Position where the fluid number "
         "density falls below n0/2 (solver/Probes.hpp)",
         rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("pressure-point", "water-height"))));
  v->set("Position", Teuchos::Array<double>(Teuchos::tuple<double>(0.0, 0.0, 0.0)),
         "[m], one value per dimension (water-height ignores the vertical one)");
  v->set("Radius re/d0", 2.1, "radius of the probe's kernel, in d0", range(0.5, 10.0));
  v->set("Sample Kinds", "fluid", "pressure-point: average over fluid particles, or over fluid and wall particles",
         rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("fluid", "fluid-and-wall"))));
  v->set("Height Method", "number-density",
         "water-height: number-density (the first z where n_f < n0/2; a film of one layer can read 0) or "
         "column-volume (the volume per unit area of the fluid column connected to the floor within Radius of the "
         "line, cone-weighted; one layer reads d0) (solver/Probes.hpp)",
         rcp(new Teuchos::StringValidator(Teuchos::tuple<std::string>("number-density", "column-volume"))));
  return v;
}

RCP<const ParameterList> case_valid_parameters() {
  static RCP<ParameterList> v;
  if (!v.is_null()) return v;
  v = rcp(new ParameterList("mpsflow"));
  v->set("Dimension", 3, "2 or 3 (compile-time in the solver: both are built)",
         rcp(new Teuchos::EnhancedNumberValidator<int>(2, 3)));
  v->set("Case Name", "case", "a name for logs and the run summary");
  ParameterList& fluid = v->sublist("Fluid", false, "fluid properties");
  fluid.set("Density", 1000.0, "rho [kg/m^3]", range(1e-3, 1e6));
  v->sublist("Scene", false, "geometry and body force").setParameters(*SceneDescription::getValidParameters());
  v->sublist("Scheme", false, "MPS operators").setParameters(*Scheme::getValidParameters());
  v->sublist("Time", false, "time stepping").setParameters(*time_valid_parameters());
  ParameterList& ns = v->sublist("Neighbor Search", false, "cell-grid neighbour search");
  ns.set("Reorder Interval", 1, "reorder the particles by cell every this many steps (locality; without a skin "
         "the lists are rebuilt every step whatever this is; with one, particles are reordered at each list rebuild)",
         rcp(new Teuchos::EnhancedNumberValidator<int>(1, 1000000)));
  ns.set("Skin", 0.0,
         "Verlet skin [d0]: 0 rebuilds the lists every step; s > 0 searches at re + s d0 and filters the exact lists "
         "from those candidates until some particle has moved s d0 / 2 (exact either way)", range(0.0, 4.0));
  ns.set("Verify Lists", false,
         "check every step's lists against brute force (every pair: O(N^2), for tests and debugging only)");
  ns.set("Skip Idle Solids", true,
         "wall and dummy particles with no fluid in reach get no neighbour list (they take part in nothing)");
  v->sublist("Linear Solver", false, "the PPE solver").setParameters(*LinearSolver::getValidParameters());
  v->sublist("Output", false, "files").setParameters(*output_valid_parameters());
  v->sublist("Probes", false, "one sublist per probe, each with the entries of a Probe");
  v->sublist("Parallel", false, "MPI domain decomposition (used when mpirun starts several ranks)")
      .setParameters(*parallel_valid_parameters());
  return v;
}

namespace {
void validate_sublist(ParameterList& params, const std::string& name, const ParameterList& valid, int depth) {
  params.sublist(name).validateParametersAndSetDefaults(valid, depth);
}
}  // namespace

namespace {
/// A probe must sample inside the tank (water-height: its horizontal position only).
void check_probe_inside(const ParameterList& probe, const std::string& entry, const SceneDescription& s, int dim) {
  const auto pos = probe.get<Teuchos::Array<double>>("Position");
  if (int(pos.size()) != dim)
    throw std::invalid_argument("\"" + entry + "/Position\" needs " + std::to_string(dim) +
                                " components (the case's Dimension), got " + std::to_string(pos.size()));
  const bool height = probe.get<std::string>("Type") == "water-height";
  for (int k = 0; k < dim - (height ? 1 : 0); ++k) {
    const double lo = s.tank_lo[k], hi = s.tank_lo[k] + s.tank_size[k];
    if (!(pos[k] >= lo && pos[k] <= hi)) {
      std::ostringstream os;
      os << "\"" << entry << "/Position\" lies outside the tank: component " << k << " = " << pos[k]
         << " m, the tank's inside " << lo << " to " << hi << " m";
      throw std::invalid_argument(os.str());
    }
  }
}
}  // namespace

namespace {
/// Teuchos' validator messages run to 10-20 lines with the build machine's include path, "Throw number" and
/// "ANONYMOUS->" in them; a user needs one line: the entry as the case writes it, the value, what is valid.
std::string one_line(const std::string& raw) {
  std::istringstream in(raw);
  std::string line, flat;
  const std::regex source_line(R"(^\S+\.(hpp|cpp|h):[0-9]+:?$)");
  while (std::getline(in, line)) {
    const size_t a = line.find_first_not_of(" \t"), b = line.find_last_not_of(" \t\r");
    if (a == std::string::npos) continue;
    line = line.substr(a, b - a + 1);
    if (std::regex_match(line, source_line) || line.rfind("Throw number", 0) == 0 ||
        line.rfind("Throw test that evaluated", 0) == 0)
      continue;
    flat += (flat.empty() ? "" : " ") + line;
  }
  flat = std::regex_replace(flat, std::regex("ANONYMOUS->"), "");
  flat = std::regex_replace(flat, std::regex("->"), "/");
  std::smatch m;
  // A number out of its validator's range.
  if (std::regex_search(flat, m, std::regex(R"re(The "([^"]+)" parameter in the "([^"]+)" sublist .*Min: (\S+) Max: (\S+) Value entered: (\S+))re")))
    return "\"" + (m[2].str() == "ANONYMOUS" ? "" : m[2].str() + "/") + m[1].str() + "\" = " + m[5].str() +
           " is out of range; valid: " + m[3].str() + " to " + m[4].str();
  // An entry the valid list does not have (misspelt): its name, where, and the names that are valid there.
  if (std::regex_search(flat, m, std::regex(R"re(the parameter \{name="([^"]+)",type="([^"]+)",value="[^"]*"\} in the parameter \(sub\)list "([^"]+)" was not found in the list of valid parameters! The valid parameters and types are: \{(.*)\})re"))) {
    std::string names;
    const std::string listed = m[4].str();
    const std::regex name_re(R"re("([^"]+)" :)re");
    for (auto it = std::sregex_iterator(listed.begin(), listed.end(), name_re); it != std::sregex_iterator(); ++it)
      names += (names.empty() ? "\"" : ", \"") + (*it)[1].str() + "\"";
    const std::string where = m[3].str() == "ANONYMOUS" ? "" : m[3].str() + "/";
    return "\"" + where + m[1].str() + "\" is not a valid entry (" + m[2].str() + "); valid here: " + names;
  }
  // A string outside a StringValidator's list.
  if (std::regex_search(flat, m, std::regex(R"re(The "([^"]+)" parameter in the "([^"]+)" sublist .*Acceptable Values: \{([^}]*)\} Value entered: (.*)$)re")))
    return "\"" + m[2].str() + "/" + m[1].str() + "\" = \"" + m[4].str() + "\" is not a valid choice; valid: " + m[3].str();
  // A string that is none of its validator's choices.
  if (std::regex_search(flat, m, std::regex(R"re(the value "([^"]*)" is not recognized for the parameter "([^"]+)" in the sublist "([^"]+)"\. Valid values include: \{ (.*) \})re"))) {
    const std::string choices = std::regex_replace(m[4].str(), std::regex(R"(" ")"), "\", \"");
    return "\"" + m[3].str() + "/" + m[2].str() + "\" = \"" + m[1].str() + "\" is not a valid choice; valid: " + choices;
  }
  return flat;
}
}  // namespace

namespace {
/// Output/Directory must be a path the run can create and write: not empty, no existing part of it a file,
/// its nearest existing ancestor a writable directory. Checked before anything is created.
void check_output_directory(const ParameterList& params) {
  if (!params.isSublist("Output") || !params.sublist("Output").isParameter("Directory")) return;
  const auto& entry = params.sublist("Output").getEntry("Directory");
  if (!entry.isType<std::string>()) return;  // the validator names a wrong type
  const std::string dir = Teuchos::getValue<std::string>(entry);
  if (dir.find_first_not_of(" ") == std::string::npos)
    throw std::invalid_argument("\"Output/Directory\" is empty; valid: a directory to write the run into");
  std::error_code ec;
  std::filesystem::path p = std::filesystem::absolute(dir, ec).lexically_normal();
  while (!p.empty() && !std::filesystem::exists(p, ec)) {
    if (p == p.parent_path()) break;
    p = p.parent_path();
  }
  if (!std::filesystem::is_directory(p, ec))
    throw std::invalid_argument("\"Output/Directory\" = \"" + dir + "\" cannot be made: " + p.string() +
                                " is a file, not a directory");
  if (::access(p.c_str(), W_OK | X_OK) != 0)
    throw std::invalid_argument("\"Output/Directory\" = \"" + dir + "\" cannot be made: " + p.string() +
                                " is not writable");
}
}  // namespace

namespace {
/// A number given as a string (type="string" in the XML) is taken when it reads as one, as Teuchos does; one
/// that does not is named here with its entry (Teuchos says only "stod").
void check_string_numbers(const ParameterList& given, const ParameterList& valid, const std::string& path) {
  for (auto it = given.begin(); it != given.end(); ++it) {
    const std::string& name = given.name(it);
    const Teuchos::ParameterEntry& e = given.entry(it);
    const Teuchos::ParameterEntry* v = valid.getEntryPtr(name);
    if (!v) continue;  // unknown entries are Teuchos' to name
    if (e.isList() && v->isList()) {
      check_string_numbers(Teuchos::getValue<ParameterList>(e), Teuchos::getValue<ParameterList>(*v), path + name + "/");
      continue;
    }
    if (!e.isType<std::string>() || v->isType<std::string>()) continue;
    const std::string text = Teuchos::getValue<std::string>(e);
    char* end = nullptr;
    const bool real = v->isType<double>(), integer = v->isType<int>();
    if (real) std::strtod(text.c_str(), &end);
    else if (integer) std::strtol(text.c_str(), &end, 10);
    else continue;
    if (text.empty() || end == text.c_str() || *end != '\0')
      throw std::invalid_argument("\"" + path + name + "\" = \"" + text + "\" (type=\"string\") is not " +
                                  (real ? "a real number" : "an integer") + "; valid: type=\"" +
                                  (real ? "double" : "int") + "\" with a number");
  }
}
}  // namespace

void validate_case(ParameterList& params, const std::string& source) {
  try {
    // Without a Scene the defaults would make one silently: a case must say what it simulates.
    const auto valid = case_valid_parameters();
    params.validateParameters(*valid, 0);  // first: a misspelt "Scene" is named as what it is
    if (!params.isSublist("Scene"))
      throw std::invalid_argument("no \"Scene\" sublist: a case gives its Particle Spacing, Tank and Water "
                                  "(see input/hydrostatic/excited-tank-3d.xml)");
    // The defaults would fill in a tank and water the case never described (an overlay such as
    // input/dambreak/coarse.xml run alone): a case names them itself.
    for (const char* part : {"Tank/Size", "Water/Upper Corner"}) {
      const std::string entry = part, list = entry.substr(0, entry.find('/')), name = entry.substr(entry.find('/') + 1);
      const ParameterList& scene = params.sublist("Scene");
      if (!scene.isSublist(list) || !scene.sublist(list).isParameter(name))
        throw std::invalid_argument("\"Scene/" + entry + "\" is not given: a case describes its tank and water "
                                    "itself (an overlay file such as input/dambreak/coarse.xml goes with --overlay "
                                    "after a case)");
    }
    check_output_directory(params);
    check_string_numbers(params, *valid, "");
    params.validateParametersAndSetDefaults(*valid, 0);
    validate_sublist(params, "Fluid", valid->sublist("Fluid"), 1000);
    SceneDescription::validate(params.sublist("Scene"));
    const int dim = params.get<int>("Dimension");
    ParameterList scene_copy = params.sublist("Scene");
    const SceneDescription scene = SceneDescription::from_parameters(scene_copy, dim);
    scene.check_geometry(dim);
    validate_sublist(params, "Scheme", valid->sublist("Scheme"), 1000);
    Scheme::check_combinations(params.sublist("Scheme"));
    validate_sublist(params, "Time", valid->sublist("Time"), 1000);
    validate_sublist(params, "Neighbor Search", valid->sublist("Neighbor Search"), 1000);
    validate_sublist(params, "Output", valid->sublist("Output"), 1000);
    validate_sublist(params, "Parallel", valid->sublist("Parallel"), 1000);
    validate_sublist(params, "Linear Solver", valid->sublist("Linear Solver"), 0);
    ParameterList& probes = params.sublist("Probes");
    for (auto it = probes.begin(); it != probes.end(); ++it) {
      const std::string& name = probes.name(it);
      if (!probes.isSublist(name))
        throw std::invalid_argument("\"Probes/" + name + "\" must be a sublist (one per probe)");
      probes.sublist(name).validateParametersAndSetDefaults(*probe_valid_parameters());
      check_probe_inside(probes.sublist(name), "Probes/" + name, scene, dim);
    }
  } catch (const std::exception& e) {
    throw std::invalid_argument(source + ": invalid case parameters: " + one_line(e.what()) +
                                " (mpsflow --print-valid-params lists every entry and its valid values)");
  }
}

namespace {
std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '/') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

/// Parameter names may hold a '/' themselves ("Gradient re/d0"): where a part is not a sublist of the valid
/// list, it is joined with the parts after it until it names a sublist or an entry.
std::vector<std::string> join_slashed_names(const std::vector<std::string>& parts) {
  std::vector<std::string> out;
  const ParameterList* valid = case_valid_parameters().get();
  for (size_t k = 0; k < parts.size(); ++k) {
    std::string name = parts[k];
    if (valid && !(out.size() == 1 && out[0] == "Probes")) {
      size_t m = k;
      while (!valid->isSublist(name) && !valid->isParameter(name) && m + 1 < parts.size()) {
        const std::string joined = name + "/" + parts[m + 1];
        bool prefix = valid->isSublist(joined) || valid->isParameter(joined);
        for (auto it = valid->begin(); !prefix && it != valid->end(); ++it)
          prefix = valid->name(it).rfind(joined, 0) == 0;
        if (!prefix) break;
        name = joined;
        ++m;
      }
      if (valid->isSublist(name) || valid->isParameter(name)) k = m;
      else name = parts[k];
    }
    out.push_back(name);
    if (out.size() == 2 && out[0] == "Probes") valid = probe_valid_parameters().get();
    else if (valid && valid->isSublist(name)) valid = &valid->sublist(name);
    else valid = nullptr;
  }
  return out;
}

/// The valid entry a path names, or null when the path runs through a pass-through list.
const Teuchos::ParameterEntry* valid_entry(const std::vector<std::string>& parts, bool& pass_through) {
  const ParameterList* valid = case_valid_parameters().get();
  pass_through = false;
  for (size_t k = 0; k + 1 < parts.size(); ++k) {
    if (k == 1 && parts[0] == "Probes") {  // a probe's own name
      valid = probe_valid_parameters().get();
      continue;
    }
    if (!valid->isSublist(parts[k])) {
      std::ostringstream os;
      os << "--set: \"" << parts[k] << "\" is not a sublist of " << valid->name() << "; valid sublists:";
      for (auto it = valid->begin(); it != valid->end(); ++it)
        if (valid->isSublist(valid->name(it))) os << " \"" << valid->name(it) << "\"";
      throw std::invalid_argument(os.str());
    }
    valid = &valid->sublist(parts[k]);
    if (parts[k] == "Solver Parameters" || parts[k] == "Preconditioner Parameters") {
      pass_through = true;
      return nullptr;
    }
  }
  const Teuchos::ParameterEntry* e = valid->getEntryPtr(parts.back());
  if (!e) {
    std::ostringstream os;
    os << "--set: \"" << parts.back() << "\" is not a parameter of " << valid->name() << "; valid entries:";
    for (auto it = valid->begin(); it != valid->end(); ++it) os << " \"" << valid->name(it) << "\"";
    throw std::invalid_argument(os.str());
  }
  return e;
}

void set_typed(ParameterList& list, const std::string& key, const std::string& value, const Teuchos::any& like) {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument("--set: \"" + key + "\" takes " + what + ", not \"" + value + "\"");
  };
  if (like.type() == typeid(double)) {
    char* end = nullptr;
    errno = 0;
    const double d = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || errno == ERANGE) fail("a real number (e.g. 0.25 or 1e-6)");
    list.set(key, d);
  } else if (like.type() == typeid(int)) {
    char* end = nullptr;
    errno = 0;
    const long l = std::strtol(value.c_str(), &end, 10);
    if (value.empty() || *end != '\0' || errno == ERANGE || l < INT_MIN || l > INT_MAX) fail("an integer");
    list.set(key, int(l));
  } else if (like.type() == typeid(bool)) {
    if (value == "true" || value == "1") list.set(key, true);
    else if (value == "false" || value == "0") list.set(key, false);
    else fail("true or false");
  } else if (like.type() == typeid(Teuchos::Array<double>)) {
    // Each component must read as a real: Teuchos' own reader takes "{a, b}" as {0, 0}.
    const size_t open = value.find_first_not_of(" "), close = value.find_last_not_of(" ");
    if (open == std::string::npos || value[open] != '{' || value[close] != '}') fail("an array of reals written {a, b, c}");
    Teuchos::Array<double> arr;
    std::string item;
    std::istringstream in(value.substr(open + 1, close - open - 1));
    while (std::getline(in, item, ',')) {
      char* end = nullptr;
      const double d = std::strtod(item.c_str(), &end);
      while (end && *end == ' ') ++end;
      if (end == item.c_str() || *end != '\0') fail("an array of reals written {a, b, c}");
      arr.push_back(d);
    }
    list.set(key, arr);
  } else {
    list.set(key, value);
  }
}
}  // namespace

void apply_override(ParameterList& params, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--set expects KEY=VALUE with KEY a path such as Scheme/Laplacian, got \"" +
                                assignment + "\"");
  const std::vector<std::string> parts = join_slashed_names(split_path(assignment.substr(0, eq)));
  const std::string value = assignment.substr(eq + 1);
  bool pass_through = false;
  const Teuchos::ParameterEntry* valid = valid_entry(parts, pass_through);
  ParameterList* list = &params;
  for (size_t k = 0; k + 1 < parts.size(); ++k) list = &list->sublist(parts[k]);
  const std::string& key = parts.back();
  if (valid) {
    set_typed(*list, key, value, valid->getAny(false));
  } else if (list->isParameter(key)) {
    set_typed(*list, key, value, list->getEntry(key).getAny(false));
  } else {  // a new Belos / Ifpack2 entry: the most specific type the text reads as
    char* end = nullptr;
    const long l = std::strtol(value.c_str(), &end, 10);
    if (*end == '\0' && !value.empty()) { list->set(key, int(l)); return; }
    const double d = std::strtod(value.c_str(), &end);
    if (*end == '\0' && !value.empty()) { list->set(key, d); return; }
    if (value == "true" || value == "false") { list->set(key, value == "true"); return; }
    list->set(key, value);
  }
}

namespace {
/// The values of a list without its validators (XML writers do not know the enum validators).
ParameterList values_only(const ParameterList& in) {
  ParameterList out(in.name());
  for (auto it = in.begin(); it != in.end(); ++it) {
    const std::string& name = in.name(it);
    const Teuchos::ParameterEntry& e = in.entry(it);
    if (e.isList())
      out.set(name, values_only(Teuchos::getValue<ParameterList>(e)));
    else
      out.setEntry(name, Teuchos::ParameterEntry(e.getAny(false), e.isDefault(), false, e.docString()));
  }
  return out;
}

/// Every entry as "path" -> value text, sublists flattened.
void flatten(const ParameterList& list, const std::string& prefix, std::map<std::string, std::string>& out) {
  for (auto it = list.begin(); it != list.end(); ++it) {
    const std::string path = prefix + list.name(it);
    const Teuchos::ParameterEntry& e = list.entry(it);
    if (e.isList()) flatten(Teuchos::getValue<ParameterList>(e), path + "/", out);
    else {
      std::ostringstream os;
      os.precision(17);  // a change in the last digits of a real is a change
      e.getAny(false).print(os);
      out[path] = os.str();
    }
  }
}

bool restart_may_change(const std::string& path) {
  // what ends the run or how it is solved and written, never what is solved
  static const char* allowed[] = {"Time/End Time", "Time/Maximum Steps", "Time/Maximum Fluid Speed", "Output/",
                                  "Parallel/", "Linear Solver/"};
  for (const char* a : allowed)
    if (path.rfind(a, 0) == 0) return true;
  return false;
}
}  // namespace

std::string case_to_xml(const ParameterList& params) {
  std::ostringstream os;
  Teuchos::writeParameterListToXmlOStream(values_only(params), os);
  return os.str();
}


void check_restart_changes(const ParameterList& checkpoint, const ParameterList& restart, const std::string& source) {
  std::map<std::string, std::string> before, after;
  flatten(checkpoint, "", before);
  flatten(restart, "", after);
  std::string changed;
  int count = 0;
  auto note = [&](const std::string& path, const std::string& was, const std::string& now) {
    if (restart_may_change(path)) return;
    if (count++ < 3) changed += (changed.empty() ? "" : "; ") + ("\"" + path + "\" " + was + " -> " + now);
  };
  for (const auto& [path, v] : before) {
    const auto it = after.find(path);
    if (it == after.end()) note(path, "= " + v, "removed");
    else if (it->second != v) note(path, "= " + v, it->second);
  }
  for (const auto& [path, v] : after)
    if (!before.count(path)) note(path, "unset", v);
  if (count > 0)
    throw std::invalid_argument(source + ": a restart cannot change the scene or the method: " + changed +
                                (count > 3 ? " (and " + std::to_string(count - 3) + " more)" : "") +
                                "; valid changes: Time/End Time, Time/Maximum Steps, Time/Maximum Fluid Speed, Output/..., Parallel/..., "
                                "Linear Solver/...");
}

namespace {
/// The deepest element nesting of an XML text (a cheap scan of its tags): Teuchos' reader recurses once per
/// level and overflows the stack on a file nested tens of thousands deep.
int xml_depth(const std::string& text) {
  int depth = 0, deepest = 0;
  for (size_t i = text.find('<'); i != std::string::npos; i = text.find('<', i + 1)) {
    const char next = i + 1 < text.size() ? text[i + 1] : '\0';
    if (next == '?' || next == '!') continue;
    const size_t end = text.find('>', i);
    if (end == std::string::npos) break;
    if (next == '/') --depth;
    else if (text[end - 1] != '/') deepest = std::max(deepest, ++depth);
  }
  return deepest;
}

/// Teuchos reads a type="double" value="fast" as 0 and an Array(double) "{a, b}" as {0, 0}: every typed
/// number of the file must read as one, or the file is refused naming the entry.
void check_typed_values(const std::string& text, const std::string& source) {
  const std::regex tag(R"re(<Parameter\b([^>]*)>)re"), attr(R"re((\w+)\s*=\s*"([^"]*)")re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), tag); it != std::sregex_iterator(); ++it) {
    std::map<std::string, std::string> a;
    const std::string body = (*it)[1].str();
    for (auto at = std::sregex_iterator(body.begin(), body.end(), attr); at != std::sregex_iterator(); ++at)
      a[(*at)[1].str()] = (*at)[2].str();
    const std::string type = a["type"], value = a["value"];
    auto reads = [](const std::string& v, bool integer) {
      char* end = nullptr;
      if (integer) std::strtol(v.c_str(), &end, 10);
      else std::strtod(v.c_str(), &end);
      while (end && *end == ' ') ++end;
      return !v.empty() && end != v.c_str() && *end == '\0';
    };
    bool ok = true;
    if (type == "double" || type == "int") {
      ok = reads(value, type == "int");
    } else if (type == "Array(double)" || type == "Array(int)") {
      const size_t open = value.find('{'), close = value.rfind('}');
      ok = open != std::string::npos && close != std::string::npos && close > open;
      std::istringstream in(ok ? value.substr(open + 1, close - open - 1) : "");
      std::string item;
      while (ok && std::getline(in, item, ','))
        ok = reads(item.substr(std::min(item.find_first_not_of(' '), item.size())), type == "Array(int)");
    }
    if (!ok)
      throw std::invalid_argument(source + ": \"" + a["name"] + "\" has type=\"" + type + "\" but value=\"" + value +
                                  "\", which does not read as " +
                                  (type.rfind("Array", 0) == 0 ? "an array {a, b, c} of numbers" : "a number"));
  }
}

RCP<ParameterList> parse_xml(const std::string& text, const std::string& source) {
  check_typed_values(text, source);
  const int depth = xml_depth(text);
  if (depth > 64)
    throw std::invalid_argument(source + ": not a case: its elements nest " + std::to_string(depth) +
                                " levels deep (a case needs a few; more than 64 are refused)");
  try {
    return Teuchos::getParametersFromXmlString(text);
  } catch (const std::exception& e) {
    throw std::invalid_argument(source + ": not a Teuchos ParameterList XML: " + one_line(e.what()));
  }
}
}  // namespace

void merge_overlay(ParameterList& params, const ParameterList& overlay) {
  const char* const kSolver = "Linear Solver";
  const char* const kPrec = "Preconditioner";
  const char* const kPrecParams = "Preconditioner Parameters";
  const bool switches = overlay.isSublist(kSolver) && overlay.sublist(kSolver).isParameter(kPrec) &&
                        params.isSublist(kSolver) && params.sublist(kSolver).isParameter(kPrec) &&
                        !(overlay.sublist(kSolver).getEntry(kPrec) == params.sublist(kSolver).getEntry(kPrec));
  if (switches && params.sublist(kSolver).isSublist(kPrecParams)) params.sublist(kSolver).remove(kPrecParams);
  params.setParameters(overlay);
}

RCP<ParameterList> read_case(const std::string& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw std::invalid_argument(file + ": is a directory, not a case file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::invalid_argument(file + ": cannot open the case file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw std::invalid_argument(file + ": the case file is empty");
  if (text.find('\0') != std::string::npos)
    throw std::invalid_argument(file + ": not a case: a binary file, not a ParameterList XML");
  return parse_xml(text, file);
}

RCP<ParameterList> case_from_xml(const std::string& xml, const std::string& source) { return parse_xml(xml, source); }



namespace {
/// MemAvailable of /proc/meminfo in bytes; 0 where it cannot be read (then no limit is known).
double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0.0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024.0;
  return 0.0;
}
}  // namespace

void check_memory(const ParameterList& params, const std::string& source) {
  // Peak resident memory measured on the dam-break cases (doc/performance.md, "Memory per particle"): 1.10 kB
  // per particle in 3D with the kept pair distances, over a 56 MB base; 1.5 kB leaves a margin for the lists and
  // the PPE growing in a violent flow, and serves 2D, which needs less.
  const double bytes_per_particle = 1536.0, base = 64.0 * 1024 * 1024;
  const int dim = params.get<int>("Dimension");
  ParameterList scene_copy = params.sublist("Scene");
  const SceneDescription scene = SceneDescription::from_parameters(scene_copy, dim);
  const ParameterList& sch = params.sublist("Scheme");
  double re = 0.0;
  for (const char* e : {"Number Density re/d0", "Gradient re/d0", "Laplacian re/d0", "Source re/d0"})
    re = std::max(re, sch.get<double>(e));
  const double n = scene.estimate_particles(dim, re * scene.d0);
  const double need = base + n * bytes_per_particle, have = available_memory_bytes();
  if (have > 0.0 && need > have) {
    std::ostringstream os;
    os.precision(3);
    os << source << ": about " << n << " particles (Scene/Particle Spacing = " << scene.d0 << " m) need an estimated "
       << need / 1e9 << " GB, more than the " << have / 1e9
       << " GB available on this machine; choose a coarser Particle Spacing, or run with --ignore-memory-limit";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace mpsflow
