// The Hertz comparison block of `contactmg run` ([verification.hertz]): the
// finest level's contact force, contact radius and peak pressure next to
// Hertz's a and p₀ for that force (contact/hertz.hh), printed and returned as
// the report's result.contact.hertz.
#pragma once

#include <string>
#include <vector>

#include "apps/constrained_solve.hh"
#include "apps/json.hh"
#include "apps/run_config.hh"
#include "grid/mesh.hh"

namespace cmg::apps {

/// `level` is the finest solved level of a signorini run with a contact
/// summary, `mesh` its mesh. Prints the block unless `quiet`.
Json hertz_report(const HertzInput& hertz, const grid::Mesh& mesh, const ConstrainedLevel& level, bool quiet);

/// "open DIR/NAME.xdmf in ParaView (fields: ...)" for the output of a
/// contact run: where to look, and what to colour by.
void print_paraview_hint(const std::string& directory, const std::string& name);

/// The fields the hint names (written by run_command for an elastic body in
/// contact; tests check that the file has them).
const std::vector<std::string>& contact_output_fields();

}  // namespace cmg::apps
