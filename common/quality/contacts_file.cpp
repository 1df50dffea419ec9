#include "quality/contacts_file.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <optional>
#include <ostream>
#include <sstream>
#include <string_view>

namespace dtgrasp::quality {

namespace {

std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

// (Appending, not operator+ on a temporary: g++ 12 warns -Wrestrict on "'" + string.)
std::string Quoted(std::string_view token) {
  std::string out;
  out.reserve(token.size() + 2);
  out += '\'';
  out += token;
  out += '\'';
  return out;
}

class Parser {
 public:
  explicit Parser(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& message) const {
    throw ContactsFileError(source_ + ":" + std::to_string(line_) + ": " + message);
  }

  double Number(std::string_view token) const {
    double value = 0.0;
    std::string_view t = token;
    if (!t.empty() && t.front() == '+') t.remove_prefix(1);  // from_chars takes no '+'
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (ec != std::errc() || end != t.data() + t.size()) Fail(Quoted(token) + " is not a number");
    if (!std::isfinite(value)) Fail(Quoted(token) + " is not finite");
    return value;
  }

  void Line(std::string_view text) {
    ++line_;
    const std::size_t hash = text.find('#');
    if (hash != std::string_view::npos) text = text.substr(0, hash);
    const std::vector<std::string_view> t = Tokens(text);
    if (t.empty()) return;
    const std::string_view key = t[0];
    auto numbers = [&](std::size_t count) {
      if (t.size() - 1 != count) {
        Fail(std::string(key) + " needs " + std::to_string(count) + " number" + (count == 1 ? "" : "s") + ", got " +
             std::to_string(t.size() - 1));
      }
      std::vector<double> v;
      for (std::size_t i = 1; i < t.size(); ++i) v.push_back(Number(t[i]));
      return v;
    };
    if (key == "center" || key == "centre") {
      if (center_line_) Fail(std::string(key) + " given twice (first on line " + std::to_string(*center_line_) + ")");
      const auto v = numbers(3);
      file_.p_OCm = Eigen::Vector3d(v[0], v[1], v[2]);
      center_line_ = line_;
    } else if (key == "max_radius") {
      if (radius_line_) Fail("max_radius given twice (first on line " + std::to_string(*radius_line_) + ")");
      const auto v = numbers(1);
      if (!(v[0] > 0.0)) Fail("max_radius must be > 0, got " + std::string(t[1]));
      file_.max_radius = v[0];
      radius_line_ = line_;
    } else if (key == "contact") {
      const auto v = numbers(6);
      const Eigen::Vector3d normal(v[3], v[4], v[5]);
      const double length = normal.norm();
      if (!(length > 0.0) || !std::isfinite(length)) Fail("contact normal is zero");
      if (std::abs(length - 1.0) > kUnitNormalTolerance) {
        std::ostringstream msg;
        msg << "contact normal (" << t[4] << ", " << t[5] << ", " << t[6] << ") has length " << length
            << ", not 1: the format takes unit normals (lengths within " << kUnitNormalTolerance << " of 1)";
        Fail(msg.str());
      }
      file_.contacts.push_back({Eigen::Vector3d(v[0], v[1], v[2]), normal / length});
    } else {
      Fail("unknown statement " + Quoted(key) + " (expected center, max_radius or contact)");
    }
  }

  ContactsFile Finish() {
    if (!center_line_) throw ContactsFileError(source_ + ": no 'center x y z' line (the centre of mass)");
    if (!radius_line_) throw ContactsFileError(source_ + ": no 'max_radius r' line (the torque scale)");
    return file_;
  }

 private:
  std::string source_;
  int line_ = 0;
  ContactsFile file_;
  std::optional<int> center_line_;
  std::optional<int> radius_line_;
};

}  // namespace

ContactsFile ParseContacts(std::istream& in, const std::string& source) {
  Parser parser(source);
  std::string line;
  while (std::getline(in, line)) parser.Line(line);
  if (in.bad()) throw ContactsFileError(source + ": read error");
  return parser.Finish();
}

ContactsFile ReadContactsFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ContactsFileError(path.string() + ": cannot open the contacts file");
  return ParseContacts(in, path.string());
}

void WriteContacts(std::ostream& out, const ContactsFile& file) {
  std::ostringstream s;
  s.precision(17);
  s << "# dtgrasp contacts: point px py pz, inward normal nx ny nz (object frame)\n";
  s << "center " << file.p_OCm.x() << " " << file.p_OCm.y() << " " << file.p_OCm.z() << "\n";
  s << "max_radius " << file.max_radius << "\n";
  for (const Contact& c : file.contacts) {
    s << "contact " << c.p_OC.x() << " " << c.p_OC.y() << " " << c.p_OC.z() << "  " << c.nhat_OC_in.x() << " "
      << c.nhat_OC_in.y() << " " << c.nhat_OC_in.z() << "\n";
  }
  out << s.str();
}

}  // namespace dtgrasp::quality
