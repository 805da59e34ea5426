#include "reflo/live/json_reader.h"

#include <cctype>
#include <cstdlib>

namespace reflo::live {
namespace {

constexpr int kMaxDepth = 16;
constexpr size_t kMaxText = 1 << 20;

class Parser {
 public:
  explicit Parser(const std::string& t) : t_(t) {}

  void SkipWs() {
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\t' || t_[i_] == '\n' || t_[i_] == '\r')) ++i_;
  }
  bool Eat(char c) {
    SkipWs();
    if (i_ < t_.size() && t_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  bool AtEnd() {
    SkipWs();
    return i_ >= t_.size();
  }
  size_t pos() const { return i_; }

  bool String(std::string* out) {
    SkipWs();
    if (i_ >= t_.size() || t_[i_] != '"') return false;
    ++i_;
    out->clear();
    while (i_ < t_.size()) {
      const char c = t_[i_++];
      if (c == '"') return true;
      if (c != '\\') {
        out->push_back(c);
        continue;
      }
      if (i_ >= t_.size()) return false;
      const char e = t_[i_++];
      switch (e) {
        case 'n': out->push_back('\n'); break;
        case 't': out->push_back('\t'); break;
        case 'r': out->push_back('\r'); break;
        case 'b': out->push_back('\b'); break;
        case 'f': out->push_back('\f'); break;
        case 'u': {
          if (i_ + 4 > t_.size()) return false;
          const long code = std::strtol(t_.substr(i_, 4).c_str(), nullptr, 16);
          i_ += 4;
          // The scanner sends ASCII; anything else becomes '?'.
          out->push_back(code < 128 ? static_cast<char>(code) : '?');
          break;
        }
        default: out->push_back(e); break;
      }
    }
    return false;
  }

  bool Value(JsonValue* v, int depth) {
    if (depth > kMaxDepth) return false;
    SkipWs();
    if (i_ >= t_.size()) return false;
    const char c = t_[i_];
    if (c == '"') {
      v->type = JsonValue::Type::kString;
      return String(&v->text);
    }
    if (c == '{') {
      v->type = JsonValue::Type::kObject;
      ++i_;
      if (Eat('}')) return true;
      do {
        std::string key;
        JsonValue inner;
        if (!String(&key) || !Eat(':') || !Value(&inner, depth + 1)) return false;
      } while (Eat(','));
      return Eat('}');
    }
    if (c == '[') {
      v->type = JsonValue::Type::kArray;
      ++i_;
      if (Eat(']')) return true;
      do {
        JsonValue inner;
        if (!Value(&inner, depth + 1)) return false;
        v->items.push_back(inner.type == JsonValue::Type::kArray || inner.type == JsonValue::Type::kObject
                               ? std::string()
                               : inner.text);
      } while (Eat(','));
      return Eat(']');
    }
    if (t_.compare(i_, 4, "true") == 0 || t_.compare(i_, 5, "false") == 0) {
      const bool b = t_[i_] == 't';
      v->type = JsonValue::Type::kBool;
      v->text = b ? "true" : "false";
      v->number = b ? 1.0 : 0.0;
      i_ += b ? 4 : 5;
      return true;
    }
    if (t_.compare(i_, 4, "null") == 0) {
      v->type = JsonValue::Type::kNull;
      i_ += 4;
      return true;
    }
    const size_t begin = i_;
    while (i_ < t_.size() && (std::isdigit(static_cast<unsigned char>(t_[i_])) || t_[i_] == '-' ||
                              t_[i_] == '+' || t_[i_] == '.' || t_[i_] == 'e' || t_[i_] == 'E')) {
      ++i_;
    }
    if (i_ == begin) return false;
    v->type = JsonValue::Type::kNumber;
    v->text = t_.substr(begin, i_ - begin);
    char* end = nullptr;
    v->number = std::strtod(v->text.c_str(), &end);
    return end != nullptr && *end == '\0';
  }

 private:
  const std::string& t_;
  size_t i_ = 0;
};

}  // namespace

StatusOr<JsonObject> JsonObject::Parse(const std::string& text) {
  if (text.size() > kMaxText) return Status::InvalidInput("JSON reply too large");
  Parser p(text);
  JsonObject obj;
  if (!p.Eat('{')) return Status::InvalidInput("JSON reply is not an object");
  if (!p.Eat('}')) {
    do {
      std::string key;
      JsonValue v;
      if (!p.String(&key) || !p.Eat(':') || !p.Value(&v, 1)) {
        return Status::InvalidInput("malformed JSON near byte " + std::to_string(p.pos()));
      }
      obj.fields_[key] = std::move(v);
    } while (p.Eat(','));
    if (!p.Eat('}')) return Status::InvalidInput("malformed JSON near byte " + std::to_string(p.pos()));
  }
  if (!p.AtEnd()) return Status::InvalidInput("trailing text after JSON object");
  return obj;
}

const JsonValue* JsonObject::Find(const std::string& key) const {
  auto it = fields_.find(key);
  return it == fields_.end() ? nullptr : &it->second;
}

std::string JsonObject::GetString(const std::string& key, const std::string& fallback) const {
  const JsonValue* v = Find(key);
  if (v == nullptr || v->type == JsonValue::Type::kNull || v->type == JsonValue::Type::kArray ||
      v->type == JsonValue::Type::kObject) {
    return fallback;
  }
  return v->text;
}

bool JsonObject::GetNumber(const std::string& key, double* value) const {
  const JsonValue* v = Find(key);
  if (v == nullptr) return false;
  if (v->type == JsonValue::Type::kNumber || v->type == JsonValue::Type::kBool) {
    *value = v->number;
    return true;
  }
  if (v->type == JsonValue::Type::kString && !v->text.empty()) {
    char* end = nullptr;
    const double d = std::strtod(v->text.c_str(), &end);
    if (end != nullptr && *end == '\0') {
      *value = d;
      return true;
    }
  }
  return false;
}

}  // namespace reflo::live
