#include "yaml_util.h"

#include <cmath>

#include "text_util.h"

namespace reflo::io_internal {

long LineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

Status CheckVersionLine(const std::string& path, const std::string& header) {
  auto lines = LineReader::Open(path);
  if (!lines.ok()) return lines.status();
  std::string_view line;
  if (!(*lines)->Next(&line)) return InputError(path, 0, "empty file");
  const std::string_view t = Trim(line);
  if (t == header) return Status::Ok();
  const std::string magic = header.substr(0, header.find_last_of(' '));
  if (t.rfind(magic, 0) == 0) {
    return InputError(
        path, 1,
        "unsupported version line '" + std::string(t.substr(0, 40)) + "' (expected '" + header + "')");
  }
  return InputError(path, 1, "expected '" + header + "' as the first line");
}

StatusOr<YAML::Node> LoadYaml(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    return InputError(path, e.mark.line >= 0 ? e.mark.line + 1 : 0, "YAML: " + e.msg);
  }
}

Status CheckKeys(const std::string& path, const YAML::Node& node, const char* what,
                 std::initializer_list<const char*> allowed) {
  if (!node.IsMap()) return InputError(path, LineOf(node), std::string(what) + " must be a mapping");
  for (const auto& kv : node) {
    if (!kv.first.IsScalar())
      return InputError(path, LineOf(kv.first), "non-scalar key in " + std::string(what));
    const std::string key = kv.first.Scalar();
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      return InputError(path, LineOf(kv.first),
                        "unknown key '" + key + "' in " + what + " (allowed: " + list + ")");
    }
  }
  return Status::Ok();
}

namespace {
Status Scalar(const std::string& path, const YAML::Node& parent, const char* key, YAML::Node* out) {
  const YAML::Node node = parent[key];
  if (!node.IsDefined() || node.IsNull())
    return InputError(path, LineOf(parent), std::string("missing '") + key + "'");
  if (!node.IsScalar()) return InputError(path, LineOf(node), std::string("'") + key + "' must be a scalar");
  *out = node;
  return Status::Ok();
}
}  // namespace

Status ReadNumber(const std::string& path, const YAML::Node& parent, const char* key, double* value) {
  YAML::Node node;
  Status s = Scalar(path, parent, key, &node);
  if (!s.ok()) return s;
  if (!ParseDouble(node.Scalar(), value) || !std::isfinite(*value)) {
    return InputError(
        path, LineOf(node),
        std::string("'") + key + "' value '" + node.Scalar().substr(0, 40) + "' is not a finite number");
  }
  return Status::Ok();
}

Status ReadInt(const std::string& path, const YAML::Node& parent, const char* key, int* value) {
  YAML::Node node;
  Status s = Scalar(path, parent, key, &node);
  if (!s.ok()) return s;
  if (!ParseInt(node.Scalar(), value)) {
    return InputError(
        path, LineOf(node),
        std::string("'") + key + "' value '" + node.Scalar().substr(0, 40) + "' is not an integer");
  }
  return Status::Ok();
}

Status ReadBool(const std::string& path, const YAML::Node& parent, const char* key, bool* value) {
  YAML::Node node;
  Status s = Scalar(path, parent, key, &node);
  if (!s.ok()) return s;
  const std::string& v = node.Scalar();
  if (v == "true" || v == "True" || v == "TRUE") {
    *value = true;
  } else if (v == "false" || v == "False" || v == "FALSE") {
    *value = false;
  } else {
    return InputError(path, LineOf(node),
                      std::string("'") + key + "' value '" + v.substr(0, 40) + "' is not true or false");
  }
  return Status::Ok();
}

}  // namespace reflo::io_internal
