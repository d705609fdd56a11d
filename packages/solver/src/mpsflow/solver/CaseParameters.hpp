#pragma once
/// \file CaseParameters.hpp
/// \brief The case ParameterList: its valid entries (gathered from every component), validation with
/// errors that name the file, overlays and --set KEY=VALUE overrides.
#include <Teuchos_ParameterList.hpp>
#include <Teuchos_RCP.hpp>
#include <string>

namespace mpsflow {

/// Every valid entry of a case, with docs and validators. "Probes" holds one sublist per probe, each
/// valid as probe_valid_parameters(); "Linear Solver" passes its two sublists to Belos and Ifpack2.
Teuchos::RCP<const Teuchos::ParameterList> case_valid_parameters();
Teuchos::RCP<const Teuchos::ParameterList> probe_valid_parameters();
Teuchos::RCP<const Teuchos::ParameterList> time_valid_parameters();
Teuchos::RCP<const Teuchos::ParameterList> output_valid_parameters();
Teuchos::RCP<const Teuchos::ParameterList> parallel_valid_parameters();

/// Validates the whole case and fills in defaults; throws std::invalid_argument naming `source`, the
/// parameter and (where the validator knows them) the valid choices.
void validate_case(Teuchos::ParameterList& params, const std::string& source);

/// Refuses, before anything is allocated, a case whose estimated memory (particle count from the lattice
/// times the measured bytes per particle, doc/performance.md) exceeds this machine's available memory
/// (/proc/meminfo MemAvailable). The message gives the estimate and the limit; `mpsflow --ignore-memory-limit`
/// skips the check. Call after validate_case.
void check_memory(const Teuchos::ParameterList& params, const std::string& source);

/// Applies "Path/To/Entry=value": the type comes from the valid list (or the entry already set).
void apply_override(Teuchos::ParameterList& params, const std::string& assignment);

/// The list's values without validators, as XML (parameters.xml, a checkpoint's record of its case).
std::string case_to_xml(const Teuchos::ParameterList& params);
/// A case from XML text; throws naming `source` when it does not parse.
Teuchos::RCP<Teuchos::ParameterList> case_from_xml(const std::string& xml, const std::string& source);

/// The entries a restart may change: when the run ends, how it writes, how it is distributed and how the PPE
/// is solved (to its tolerance), never what it simulates. Throws, naming `source`, every other entry whose value differs between the checkpoint's
/// validated list and the restart's.
void check_restart_changes(const Teuchos::ParameterList& checkpoint, const Teuchos::ParameterList& restart,
                           const std::string& source);

/// Reads a case XML; throws naming the file when it cannot be read or parsed.
Teuchos::RCP<Teuchos::ParameterList> read_case(const std::string& file);

/// Merges an overlay (--solver, --scheme, --overlay) over the case, entry by entry, with one exception: an
/// overlay that names another "Linear Solver/Preconditioner" than the case brings that preconditioner's
/// "Preconditioner Parameters" and drops the case's, which belong to the preconditioner it replaces (MueLu
/// refuses an entry it does not know, e.g. a relaxation's "relaxation: type").
void merge_overlay(Teuchos::ParameterList& params, const Teuchos::ParameterList& overlay);

}  // namespace mpsflow
