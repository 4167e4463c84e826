#include "common/cli.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <toml++/toml.h>
#include <type_traits>

#include "common/atomic_file.hpp"
#include "common/error.hpp"
#include "common/log.hpp"
#include "common/provenance.hpp"
#include "common/text.hpp"

namespace soilprobe::cli {
namespace fs = std::filesystem;

namespace {

std::string normalize_key(std::string k) {
  std::replace(k.begin(), k.end(), '-', '_');
  return k;
}

std::string describe_node(const toml::node& n) {
  std::ostringstream s;
  if (auto v = n.as_string()) s << "string \"" << v->get() << '"';
  else if (auto i = n.as_integer()) s << "integer " << i->get();
  else if (auto f = n.as_floating_point()) s << "float " << f->get();
  else if (auto b = n.as_boolean()) s << "boolean " << (b->get() ? "true" : "false");
  else if (n.is_array()) s << "an array";
  else if (n.is_table()) s << "a table";
  else s << "a date/time";
  return s.str();
}

template <class T>
std::string type_name() {
  if constexpr (std::is_same_v<T, bool>) return "a boolean";
  else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) return "a non-negative integer";
  else if constexpr (std::is_integral_v<T>) return "an integer";
  else if constexpr (std::is_floating_point_v<T>) return "a finite number";
  else if constexpr (std::is_same_v<T, std::string>) return "a string";
  else if constexpr (std::is_same_v<T, std::vector<std::string>>) return "an array of strings";
  else return "an array of finite numbers";
}

template <class T>
std::string range_text(const std::optional<T>& min, const std::optional<T>& max) {
  if constexpr (std::is_arithmetic_v<T>) {
    if (min && max) {
      std::ostringstream s;
      s << " in [" << *min << ", " << *max << "]";
      return s.str();
    }
  }
  return "";
}

// Reads a TOML node as T; returns nullopt if the node has another type.
template <class T>
std::optional<T> node_value(const toml::node& n) {
  if constexpr (std::is_same_v<T, bool>) {
    if (auto b = n.as_boolean()) return b->get();
  } else if constexpr (std::is_integral_v<T>) {
    if (auto i = n.as_integer()) {
      const std::int64_t v = i->get();
      if constexpr (std::is_unsigned_v<T>) {
        if (v < 0) return std::nullopt;
      }
      if constexpr (std::is_signed_v<T>) {
        if (v > static_cast<std::int64_t>(std::numeric_limits<T>::max()) ||
            v < static_cast<std::int64_t>(std::numeric_limits<T>::min()))
          return std::nullopt;
      }
      return static_cast<T>(v);
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    // (TOML spells nan and inf; no option means either.)
    if (auto f = n.as_floating_point()) {
      if (!std::isfinite(f->get())) return std::nullopt;
      return static_cast<T>(f->get());
    }
    if (auto i = n.as_integer()) return static_cast<T>(i->get());
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (auto s = n.as_string()) return s->get();
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    if (auto a = n.as_array()) {
      T out;
      for (const auto& e : *a) {
        if (auto str = e.as_string()) out.push_back(str->get());
        else return std::nullopt;
      }
      return out;
    }
  } else {
    if (auto a = n.as_array()) {
      T out;
      for (const auto& e : *a) {
        if (auto f = e.as_floating_point(); f && std::isfinite(f->get())) out.push_back(f->get());
        else if (auto i = e.as_integer()) out.push_back(static_cast<double>(i->get()));
        else return std::nullopt;
      }
      return out;
    }
  }
  return std::nullopt;
}

// The command line's numbers, read strictly. CLI11 reads them with strtod/strtoull, which
// take "nan" and "inf" (that no range check refuses: NaN compares false), wrap "-1" to the
// largest unsigned value, saturate an unsigned value beyond 2^64 - 1 to it, and read "010"
// as octal; an option means none of these. Blanks around the number are allowed.
enum class NumberRead { ok, not_a_number, out_of_range };

// Parses the whole of `text` as a decimal integer (T integral) or a finite number (T double).
template <class T>
NumberRead read_number(const std::string& text, T& out) {
  const std::string t = trim_blanks(text);
  if (t.empty()) return NumberRead::not_a_number;
  if constexpr (std::is_integral_v<T>) {
    const char* b = t.data();
    const char* e = t.data() + t.size();
    if (*b == '+' && ++b != e && *b == '-') return NumberRead::not_a_number;  // (from_chars takes no '+')
    if (b == e || (*b == '-' && std::is_unsigned_v<T>)) return NumberRead::not_a_number;
    const auto [end, ec] = std::from_chars(b, e, out, 10);
    if (end != e) return NumberRead::not_a_number;
    if (ec == std::errc::result_out_of_range) return NumberRead::out_of_range;
    return ec == std::errc() ? NumberRead::ok : NumberRead::not_a_number;
  } else {
    double v = 0;
    errno = 0;
    if (!parse_whole_number(t, v)) return NumberRead::not_a_number;
    if (!std::isfinite(v)) return errno == ERANGE ? NumberRead::out_of_range : NumberRead::not_a_number;
    out = static_cast<T>(v);
    return NumberRead::ok;
  }
}

// What a number option or list item must be: "expected EXPECTED, got 'TEXT'" (and why), or
// "" if `text` is one. A value that reads is also put back in plain decimal (an integer) so
// that CLI11's own conversion, which comes after, reads the same value.
template <class T>
std::string check_number(std::string& text, const std::string& expected, const std::optional<T>& min,
                         const std::optional<T>& max) {
  T v{};
  const NumberRead r = read_number(text, v);
  if (r == NumberRead::out_of_range) {
    std::string limits;
    if constexpr (std::is_integral_v<T>)
      limits = ", beyond [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
               std::to_string(std::numeric_limits<T>::max()) + "]";
    return "expected " + expected + ", got '" + text + "' (out of range" + limits + ")";
  }
  if (r != NumberRead::ok) return "expected " + expected + ", got '" + text + "'";
  if ((min && v < *min) || (max && v > *max)) return "expected " + expected + ", got '" + text + "'";
  if constexpr (std::is_integral_v<T>) text = std::to_string(v);
  return "";
}

template <class T>
CLI::Validator strict_number(const std::string& expected, std::optional<T> min, std::optional<T> max) {
  // (No description: the help text stays as CLI11 and CLI::Range make it.)
  return CLI::Validator([expected, min, max](std::string& text) { return check_number<T>(text, expected, min, max); },
                        "");
}

// A list option's items: every value given (`--steps 0.4 0.2`), each split at commas
// (`--steps 0.4,0.2`). Split here and not by CLI11's delimiter, which drops empty items
// without a word: "0.4,,0.1" is a typo, not the list 0.4, 0.1.
template <class T>
T read_list(const CLI::results_t& results, const std::string& option) {
  using Item = typename T::value_type;
  T out;
  for (const std::string& value : results) {
    for (std::string& item : split_commas(value)) {
      if (trim_blanks(item).empty())
        throw CLI::ValidationError(option, "empty item in the comma-separated list '" + value + "'");
      if constexpr (std::is_same_v<Item, std::string>) {
        out.push_back(item);
      } else {
        Item v{};
        if (read_number(item, v) != NumberRead::ok)
          throw CLI::ValidationError(option, "list item: expected " + type_name<Item>() + ", got '" + item + "'");
        out.push_back(v);
      }
    }
  }
  return out;
}

template <class T>
constexpr bool is_list_v = std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::vector<std::string>>;

std::vector<CommandFactory>& factories() {
  static std::vector<CommandFactory> f;
  return f;
}

}  // namespace

struct CommandOptions::Binding {
  std::string name;  // normalized
  CLI::Option* opt = nullptr;
  bool list = false;  // a std::vector option, split by read_list
  std::function<void(const toml::node&, const std::string& where)> set_from_toml;
  std::function<nlohmann::json()> value;
};

CommandOptions::CommandOptions(CLI::App& app, std::string command)
    : app_(app), command_(std::move(command)) {
  // A list option splits its values at commas itself (read_list). A command that still
  // asks CLI11 to split one (`->delimiter(',')`) would lose its empty items before
  // read_list sees them: undone before the arguments are parsed.
  app_.preparse_callback([this](std::size_t) {
    for (const auto& b : bindings_)
      if (b->list) b->opt->delimiter('\0');
  });
}
CommandOptions::~CommandOptions() = default;

template <class T>
CommandOptions::Binding& CommandOptions::bind(const std::string& name, T& target,
                                              CLI::Option* opt, std::optional<T> min,
                                              std::optional<T> max) {
  auto b = std::make_unique<Binding>();
  b->name = normalize_key(name);
  b->opt = opt;
  T* ptr = &target;
  const std::string expected = type_name<T>() + range_text<T>(min, max);
  b->set_from_toml = [ptr, min, max, expected, name](const toml::node& n, const std::string& where) {
    auto v = node_value<T>(n);
    if (!v) throw InputError(describe_bad_value(where, name, expected, describe_node(n)));
    if constexpr (std::is_arithmetic_v<T>) {
      if ((min && *v < *min) || (max && *v > *max))
        throw InputError(describe_bad_value(where, name, expected, describe_node(n)));
    }
    *ptr = *v;
  };
  b->value = [ptr]() { return nlohmann::json(*ptr); };
  bindings_.push_back(std::move(b));
  return *bindings_.back();
}

template <class T>
CLI::Option* CommandOptions::add(const std::string& name, T& target, const std::string& help) {
  CLI::Option* opt = nullptr;
  if constexpr (is_list_v<T>) {
    const std::string option = "--" + name;
    T* ptr = &target;
    auto read = [ptr, option](const CLI::results_t& results) {
      *ptr = read_list<T>(results, option);
      return true;
    };
    opt = app_.add_option(option, read, help, false, [ptr] { return CLI::detail::to_string(*ptr); });
    opt->type_name(CLI::detail::type_name<typename T::value_type>())
        ->type_size(1)
        ->expected(CLI::detail::expected_max_vector_size)
        ->capture_default_str();
  } else {
    opt = app_.add_option("--" + name, target, help)->capture_default_str();
    if constexpr (std::is_arithmetic_v<T>)
      opt->transform(strict_number<T>(type_name<T>(), std::nullopt, std::nullopt));
  }
  bind<T>(name, target, opt, std::nullopt, std::nullopt).list = is_list_v<T>;
  return opt;
}

template <class T>
CLI::Option* CommandOptions::add(const std::string& name, T& target, const std::string& help,
                                 T min, T max) {
  // (CLI::Range for the help text; strict_number, which runs first, for NaN, which passes it.)
  CLI::Option* opt =
      app_.add_option("--" + name, target, help)->capture_default_str()->check(CLI::Range(min, max));
  opt->transform(strict_number<T>(type_name<T>() + range_text<T>(min, max), min, max));
  bind<T>(name, target, opt, min, max);
  return opt;
}

CLI::Option* CommandOptions::flag(const std::string& name, bool& target, const std::string& help) {
  CLI::Option* opt = app_.add_flag("--" + name, target, help);
  bind<bool>(name, target, opt, std::nullopt, std::nullopt);
  return opt;
}

CLI::Option* CommandOptions::positional(const std::string& name, std::string& target,
                                        const std::string& help,
                                        const std::vector<std::string>& choices) {
  CLI::Option* opt = app_.add_option(name, target, help)->capture_default_str();
  if (!choices.empty()) opt->check(CLI::IsMember(choices));
  Binding& b = bind<std::string>(name, target, opt, std::nullopt, std::nullopt);
  if (!choices.empty()) {
    // The config file must obey the same choices as the command line.
    auto set = b.set_from_toml;
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    b.set_from_toml = [set, choices, list, name, &target](const toml::node& n,
                                                          const std::string& where) {
      set(n, where);
      if (std::find(choices.begin(), choices.end(), target) == choices.end())
        throw InputError(describe_bad_value(where, name, "one of " + list, "\"" + target + "\""));
    };
  }
  return opt;
}

#define SOILPROBE_INSTANTIATE(T)                                                              \
  template CLI::Option* CommandOptions::add<T>(const std::string&, T&, const std::string&);   \
  template CLI::Option* CommandOptions::add<T>(const std::string&, T&, const std::string&, T, \
                                               T);
SOILPROBE_INSTANTIATE(int)
SOILPROBE_INSTANTIATE(long)
SOILPROBE_INSTANTIATE(unsigned long)
SOILPROBE_INSTANTIATE(double)
#undef SOILPROBE_INSTANTIATE
template CLI::Option* CommandOptions::add<std::string>(const std::string&, std::string&,
                                                       const std::string&);
template CLI::Option* CommandOptions::add<std::vector<double>>(const std::string&,
                                                               std::vector<double>&,
                                                               const std::string&);
template CLI::Option* CommandOptions::add<std::vector<std::string>>(const std::string&,
                                                                    std::vector<std::string>&,
                                                                    const std::string&);

namespace {

// THE rule of what `command` reads of a configuration, shared by apply_config and
// config_digest: the top-level keys and the keys of the table named after the command, in
// the table's order (a later one wins), each passed to f(key, node, where) with its
// file:line. A table inside [command] is an error; so is any other table not named in
// `known_commands` (when given).
template <class F>
void for_each_command_key(const toml::table& table, const std::string& file, const std::string& command,
                          const std::vector<std::string>* known_commands, F&& f) {
  auto where_of = [&](const toml::node& n) {
    const auto& src = n.source();
    return src.begin.line ? file + ":" + std::to_string(src.begin.line) : file;
  };
  for (auto&& [k, node] : table) {
    const std::string key(k.str());
    if (!node.is_table()) {
      f(key, node, where_of(node));
    } else if (key == command) {
      for (auto&& [k2, n2] : *node.as_table()) {
        if (n2.is_table())
          throw InputError(where_of(n2) + ": unexpected table [" + command + "." + std::string(k2.str()) + "]");
        f(std::string(k2.str()), n2, where_of(n2));
      }
    } else if (known_commands &&
               std::find(known_commands->begin(), known_commands->end(), key) == known_commands->end()) {
      throw InputError(where_of(node) + ": unknown table [" + key + "] (expected [" + command +
                       "] or the name of another subcommand)");
    }
  }
}

toml::table parse_config_file(const fs::path& file) {
  try {
    return toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw InputError(file.string() + ":" + std::to_string(src.begin.line) + ":" +
                     std::to_string(src.begin.column) + ": TOML syntax error: " +
                     std::string(e.description()));
  }
}

}  // namespace

void CommandOptions::apply_config(const toml::table& table, const std::string& file,
                                  const std::vector<std::string>& known_commands) {
  for_each_command_key(table, file, command_, &known_commands,
                       [&](const std::string& key, const toml::node& node, const std::string& where) {
                         const std::string k = normalize_key(key);
                         auto it = std::find_if(bindings_.begin(), bindings_.end(),
                                                [&](const auto& b) { return b->name == k; });
                         if (it == bindings_.end()) {
                           std::string known;
                           for (const auto& b : bindings_) known += (known.empty() ? "" : ", ") + b->name;
                           throw InputError(where + ": unknown key '" + key + "' for 'soilprobe " + command_ +
                                            "' (known keys: " + known + ")");
                         }
                         if ((*it)->opt && (*it)->opt->count() > 0) return;  // the command line wins
                         (*it)->set_from_toml(node, where);
                       });
}

void CommandOptions::apply_config_file(const fs::path& file,
                                       const std::vector<std::string>& known_commands) {
  apply_config(parse_config_file(file), file.string(), known_commands);
}

std::string config_digest(const fs::path& file, const std::string& command) {
  // The values the command ends up with from the file, by the option names it sees (a later
  // key wins, as in apply_config); toml::table iterates in key order and its JSON form
  // carries no comments or layout.
  toml::table values;
  for_each_command_key(parse_config_file(file), file.string(), command, nullptr,
                       [&](const std::string& key, const toml::node& node, const std::string&) {
                         values.insert_or_assign(normalize_key(key), node);
                       });
  std::ostringstream text;
  text << toml::json_formatter{values};
  return sha256_hex(text.str());
}

nlohmann::json CommandOptions::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& b : bindings_) j[b->name] = b->value();
  return j;
}

Provenance CommandContext::provenance() const {
  Provenance p;
  p.config = config;
  if (config_file) p.add_input(*config_file);
  if (config.contains("seed") && config["seed"].is_number_unsigned())
    p.seed = config["seed"].get<std::uint64_t>();
  else if (config.contains("seed") && config["seed"].is_number_integer())
    p.seed = static_cast<std::uint64_t>(config["seed"].get<std::int64_t>());
  return p;
}

bool register_command(CommandFactory factory) {
  factories().push_back(std::move(factory));
  return true;
}

std::vector<std::unique_ptr<Command>> make_commands() {
  std::vector<std::unique_ptr<Command>> cmds;
  for (const auto& f : factories()) cmds.push_back(f());
  std::sort(cmds.begin(), cmds.end(),
            [](const auto& a, const auto& b) { return a->name() < b->name(); });
  return cmds;
}

int run_main(int argc, char** argv) {
  set_command_line(argc, argv);
  CLI::App app{
      "soilprobe: a 2D DEM of Voronoi polygons, material routines (UMAT), their calibration "
      "to DEM incremental responses, and a deal.II biaxial demo."};
  app.set_version_flag("--version", std::string("soilprobe ") + version_string());
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();
  app.require_subcommand(1);
  app.fallthrough();

  struct Sub {
    std::unique_ptr<Command> command;
    CLI::App* app = nullptr;
    std::unique_ptr<CommandOptions> options;
    std::string config;
    std::string out;
  };
  // Options bind to the members of each Sub: keep them at stable addresses.
  std::vector<std::unique_ptr<Sub>> subs;
  std::vector<std::string> names;
  for (auto& c : make_commands()) {
    auto& s = *subs.emplace_back(std::make_unique<Sub>());
    s.command = std::move(c);
    names.push_back(s.command->name());
    s.app = app.add_subcommand(s.command->name(), s.command->summary());
    s.out = "out/" + s.command->name();
    s.app->add_option("--config", s.config, "TOML configuration file (keys: the long option names)")
        ->check(CLI::ExistingFile);
    s.app->add_option("--out", s.out, "output directory")->capture_default_str();
    s.options = std::make_unique<CommandOptions>(*s.app, s.command->name());
    s.command->add_options(*s.options);
  }

  // The first word that is not an option (or --log-level's value) names the subcommand; CLI11
  // says only "A subcommand is required" of one it does not know.
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--log-level") {
      ++i;
      continue;
    }
    if (a.empty() || a[0] == '-') continue;
    if (std::find(names.begin(), names.end(), a) == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      std::fprintf(stderr, "soilprobe: error: unknown subcommand '%s' (expected one of: %s)\n", a.c_str(),
                   known.c_str());
      return exit_code::bad_input;
    }
    break;
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here too (exit code 0). A malformed command line (an unknown
    // option, a bad value, a missing argument) is bad input: exit code 2, whatever CLI11's
    // own code for it (105 for a bad value, 109 for an extra argument, ...). CLI11's message
    // names the option.
    const int code = app.exit(e);
    return code == 0 ? exit_code::ok : exit_code::bad_input;
  }

  for (auto& sp : subs) {
    Sub& s = *sp;
    if (!s.app->parsed()) continue;
    const std::string prefix = "soilprobe " + s.command->name() + ": error: ";
    try {
      init_logging(log_level);
      CommandContext ctx;
      if (!s.config.empty()) {
        ctx.config_file = fs::path(s.config);
        s.options->apply_config_file(*ctx.config_file, names);
      }
      ctx.config = s.options->to_json();
      if (s.out.empty()) throw InputError("option --out: expected a folder, got an empty name");
      ctx.out = s.out;
      // The output folder is made and tried for writing before anything is computed: a
      // command whose results cannot be written fails at once, not after an hour.
      ensure_writable_folder(ctx.out);
      // The temporaries that killed writes of earlier commands left (in the folder and in
      // its subfolders, e.g. runs/ and vtu/), of processes that no longer exist.
      if (const std::size_t n = remove_stale_temporaries(ctx.out, 1))
        spdlog::info("removed {} temporary file(s) of killed earlier runs from {}", n, ctx.out.string());
      return s.command->run(ctx);
    } catch (const InputError& e) {
      std::fprintf(stderr, "%s%s\n", prefix.c_str(), e.what());
      return exit_code::bad_input;
    } catch (const ComputationError& e) {
      std::fprintf(stderr, "%s%s\n", prefix.c_str(), e.what());
      return exit_code::computation;
    } catch (const OutputError& e) {
      std::fprintf(stderr, "%s%s\n", prefix.c_str(), e.what());
      return exit_code::output;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s%s\n", prefix.c_str(), e.what());
      return exit_code::other;
    }
  }
  return exit_code::other;
}

}  // namespace soilprobe::cli
