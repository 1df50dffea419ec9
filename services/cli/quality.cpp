// dtgrasp quality CONTACTS [--mu 1.0] [--edges 8] [--method fast|qhull] [--json]
//
// Ferrari–Canny ε, hull volume and force closure of the contacts in a plain-text file
// (format: common/quality/contacts_file.h), so dtgrasp's ε can be checked against any
// other tool on the very same contacts.

#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "commands.h"
#include "quality/contacts_file.h"
#include "quality/quality.h"

namespace dtgrasp::cli {

namespace {

struct QualityOptions {
  std::string contacts;
  double mu = 1.0;
  int edges = 8;
  std::string method = "fast";
  bool json = false;
};

/// Shortest text that reads back as the same double ("%.17g").
std::string Num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

void PrintText(const QualityOptions& o, const quality::ContactsFile& file, const quality::QualityResult& r,
               std::ostream& out) {
  out << "contacts      " << file.contacts.size() << "  (" << r.wrench_count << " wrenches: mu " << o.mu;
  if (o.mu > 0) out << ", " << o.edges << " cone edges";
  out << ")\n";
  out << "epsilon       " << Num(r.epsilon) << "\n";
  out << "volume        " << (r.volume ? Num(*r.volume) : std::string("unavailable")) << "\n";
  out << "force closure " << (r.force_closure ? "yes" : "no") << "  (" << quality::ToString(r.status) << ")\n";
  out << "method        " << o.method << (r.diagnostics.fell_back_to_qhull ? "  (fell back to qhull)" : "") << "\n";
}

void PrintJson(const QualityOptions& o, const quality::ContactsFile& file, const quality::QualityResult& r,
               std::ostream& out) {
  out << "{\n";
  out << "  \"epsilon\": " << Num(r.epsilon) << ",\n";
  out << "  \"volume\": " << (r.volume ? Num(*r.volume) : std::string("null")) << ",\n";
  out << "  \"force_closure\": " << (r.force_closure ? "true" : "false") << ",\n";
  out << "  \"wrench_count\": " << r.wrench_count << ",\n";
  out << "  \"status\": \"" << quality::ToString(r.status) << "\",\n";
  out << "  \"contacts\": " << file.contacts.size() << ",\n";
  out << "  \"mu\": " << Num(o.mu) << ",\n";
  out << "  \"cone_edges\": " << o.edges << ",\n";
  out << "  \"method\": \"" << o.method << "\"\n";
  out << "}\n";
}

}  // namespace

void RegisterQuality(CLI::App& app) {
  auto opts = std::make_shared<QualityOptions>();
  CLI::App* cmd = app.add_subcommand(
      "quality", "Ferrari-Canny epsilon, hull volume and force closure of the contacts in a file");
  cmd->add_option("contacts", opts->contacts,
                  "Contacts file: 'center x y z', 'max_radius r', then one 'contact px py pz nx ny nz' a line "
                  "(normal pointing into the object); '#' comments")
      ->required();
  cmd->add_option("--mu", opts->mu, "Coulomb friction coefficient (GraspIt!: 1.0, rubber on plastic)")
      ->check(CLI::NonNegativeNumber)
      ->default_val(1.0);
  cmd->add_option("--edges", opts->edges, "Edges of each linearised friction cone")
      ->check(CLI::Range(3, 1000))
      ->default_val(8);
  cmd->add_option("--method", opts->method, "fast: exact inner-polytope growth; qhull: the full hull (reference)")
      ->check(CLI::IsMember({"fast", "qhull"}))
      ->default_val("fast");
  cmd->add_flag("--json", opts->json, "Print the result as a JSON object");
  cmd->callback([opts]() {
    const quality::ContactsFile file = quality::ReadContactsFile(opts->contacts);
    quality::QualityRequest request;
    request.mu = opts->mu;
    request.cone_edges = opts->edges;
    request.p_OCm = file.p_OCm;
    request.max_radius = file.max_radius;
    request.compute_volume = true;
    request.method = quality::ParseMethod(opts->method);
    const quality::QualityResult result = quality::EvaluateQuality(file.contacts, request);
    if (opts->json) {
      PrintJson(*opts, file, result, std::cout);
    } else {
      PrintText(*opts, file, result, std::cout);
    }
  });
}

}  // namespace dtgrasp::cli
