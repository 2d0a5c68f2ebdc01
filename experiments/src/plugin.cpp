// Plugins of both kinds (planners, global path sources): shared objects loaded with
// dlopen, their descriptors checked, each plugin registered by name beside the built-in
// planners and sources (planner_factory.cpp). One loader and one registry for both: the
// kinds differ only in the descriptor's symbol and in what their configuration makes.
#include "capbench/experiments/plugin.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <type_traits>

#include "capbench/experiments/experiment.hpp"
#include "capbench/experiments/planner_factory.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"
#include "plugin_registry.hpp"

namespace capbench {

namespace fs = std::filesystem;

std::string to_string(PluginKind k) { return k == PluginKind::kPlanner ? "planner" : "global-path"; }

namespace {

// What tells the two kinds apart, by their configuration type.
template <class Config>
struct KindOf;
template <>
struct KindOf<PlannerPluginConfig> {
  static constexpr PluginKind kind = PluginKind::kPlanner;
  static constexpr const char* symbol = kPlannerPluginSymbol;
};
template <>
struct KindOf<GlobalPathPluginConfig> {
  static constexpr PluginKind kind = PluginKind::kGlobalPath;
  static constexpr const char* symbol = kGlobalPathPluginSymbol;
};

struct LoadedPlugin {
  PluginInfo info;
  // PlannerPluginDescriptor or GlobalPathPluginDescriptor, as info.kind says.
  const void* descriptor = nullptr;
};

// The loaded plugins by name (unique over both kinds, so that a `--set NAME.KEY` names one
// plugin) and the files they came from. Process-wide, as the dlopen handles behind it
// are: a file is loaded once and never unloaded (its code may still run on the thread of
// an episode the runner abandoned). Entries are never removed, so references stay valid.
struct Registry {
  std::mutex m;
  std::map<std::string, std::unique_ptr<LoadedPlugin>> by_name;
  std::map<std::string, std::vector<std::string>> names_by_file;  // canonical path -> names
};

Registry& registry() {
  static Registry r;
  return r;
}

bool valid_name(const std::string& n) {
  if (n.empty() || n.size() > 64) return false;
  return std::all_of(n.begin(), n.end(), [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}

// A built-in planner's or source's name, or a settings group's (whose keys a plugin's
// NAME.KEY settings would shadow).
const char* reserved_as(const std::string& name) {
  for (const char* b : {"cap", "teb", "putn", "uneven"})
    if (name == b) return "a built-in planner's";
  for (const auto& b : global_source_names())
    if (name == b) return "a built-in global path source's";
  for (const char* b : {"episode", "sim", "mpc", "ground", "variation", "robot"})
    if (name == b) return "a settings group's";
  return nullptr;
}

// file_content_hash's digest, of a file of any size (a shared object may exceed the
// limit of the input readers).
std::string content_hash(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return content_digest(s.str());
}

std::string one_line(const char* text) {
  std::string s = text ? text : "unknown error";
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// A plugin binds to the capbench code of the object that loads it. The capbench binary
// exports its symbols; a module (the Python one) was loaded by its host with RTLD_LOCAL,
// which hides them from later objects: promote it to the global scope once. (For the
// binary, dlopen by its path finds nothing to promote and does nothing.)
void expose_loader_symbols() {
  static std::once_flag once;
  static const int anchor = 0;
  std::call_once(once, [] {
    Dl_info self{};
    if (::dladdr(&anchor, &self) && self.dli_fname) (void)::dlopen(self.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
  });
}

std::string no_symbol_rule(PluginKind kind) {
  const bool planner = kind == PluginKind::kPlanner;
  return std::string("has no symbol ") + (planner ? kPlannerPluginSymbol : kGlobalPathPluginSymbol) +
         ": not a capbench " + to_string(kind) + " plugin (see capbench/experiments/plugin.hpp: " +
         (planner ? "CAPBENCH_PLANNER_PLUGIN" : "CAPBENCH_GLOBAL_PATH_PLUGIN") + ")";
}

// One file being loaded: its handle until it registers something, and the refusal
// that closes it.
struct Loading {
  void* handle = nullptr;
  const std::string& file;   // as given, for messages
  const std::string& field;
  const std::string& key;    // canonical path
  [[noreturn]] void refuse(const std::string& rule) const {
    ::dlclose(handle);
    throw InputError(file, field, rule);
  }
};

// The plugin of one kind the file defines, checked; nullptr when it has no entry point
// of that kind. Its name must be free in `reg` and among `same_file` (the other kind's).
template <class Config>
std::unique_ptr<LoadedPlugin> checked_entry(const Loading& l, const Registry& reg,
                                            const std::vector<std::unique_ptr<LoadedPlugin>>& same_file) {
  using K = KindOf<Config>;
  using Descriptor = PluginDescriptor<Config>;
  ::dlerror();
  void* sym = ::dlsym(l.handle, K::symbol);
  if (!sym) return nullptr;
  using Entry = const Descriptor* (*)();
  const Descriptor* d = nullptr;
  try {
    d = reinterpret_cast<Entry>(sym)();
  } catch (const std::exception& ex) {
    l.refuse(std::string(K::symbol) + "() threw: " + ex.what());
  }
  if (!d) l.refuse(std::string(K::symbol) + "() returned no descriptor");
  const std::string kind = to_string(K::kind);
  if (d->abi_version != kPluginAbiVersion)
    l.refuse("built for " + kind + " plugin ABI " + std::to_string(d->abi_version) +
             ", this capbench " CAPBENCH_VERSION_STRING " has ABI " + std::to_string(kPluginAbiVersion) +
             ": rebuild it against this capbench's headers");
  const std::string name = d->name ? d->name : "";
  if (!valid_name(name)) l.refuse("its " + kind + " plugin's name '" + excerpt(name) + "' is not 1 to 64 of [a-z0-9_]");
  if (const char* what = reserved_as(name)) l.refuse("its " + kind + " plugin's name '" + name + "' is " + what);
  if (const auto it = reg.by_name.find(name); it != reg.by_name.end())
    l.refuse("its " + kind + " plugin's name '" + name + "' is taken by the " + to_string(it->second->info.kind) +
             " plugin " + it->second->info.file);
  for (const auto& other : same_file)
    if (other->info.name == name) l.refuse("its planner and global-path plugins have the same name '" + name + "'");
  if (!d->make_config) l.refuse("its " + kind + " plugin's descriptor has no make_config");

  auto p = std::make_unique<LoadedPlugin>();
  p->descriptor = d;
  p->info.kind = K::kind;
  p->info.name = name;
  p->info.file = l.key;
  p->info.description = d->description ? d->description : "";
  p->info.capbench_version = d->capbench_version ? d->capbench_version : "";
  p->info.abi_version = d->abi_version;
  return p;
}

// The plugins of the file at `path`, loaded and registered on first use. `wanted`: the
// kind the caller asks for (its refusal names that kind's symbol), or null for any.
std::vector<PluginInfo> load_file(const std::string& path, const std::string& field, const PluginKind* wanted) {
  const fs::path abs = fs::absolute(path).lexically_normal();
  std::error_code ec;
  if (!fs::exists(abs, ec)) throw InputError(path, field, "file not found");
  if (!fs::is_regular_file(abs, ec)) throw InputError(path, field, "not a regular file");
  const std::string key = fs::weakly_canonical(abs, ec).string();

  Registry& reg = registry();
  std::lock_guard<std::mutex> lk(reg.m);
  std::vector<PluginInfo> out;
  if (const auto it = reg.names_by_file.find(key); it != reg.names_by_file.end()) {
    for (const auto& n : it->second) out.push_back(reg.by_name.at(n)->info);
    return out;
  }
  expose_loader_symbols();
  // RTLD_NOW: a symbol the loader does not have is an error here, not a crash in the
  // middle of an episode.
  void* handle = ::dlopen(key.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw InputError(path, field, "cannot be loaded as a shared object: " + one_line(::dlerror()));
  const Loading l{handle, path, field, key};
  std::vector<std::unique_ptr<LoadedPlugin>> found;
  if (auto p = checked_entry<PlannerPluginConfig>(l, reg, found)) found.push_back(std::move(p));
  if (auto p = checked_entry<GlobalPathPluginConfig>(l, reg, found)) found.push_back(std::move(p));
  if (found.empty())
    l.refuse(wanted ? no_symbol_rule(*wanted)
                    : std::string("has neither ") + kPlannerPluginSymbol + " nor " + kGlobalPathPluginSymbol +
                          ": not a capbench plugin (see capbench/experiments/plugin.hpp)");
  const std::string hash = content_hash(key);
  auto& names = reg.names_by_file[key];
  for (auto& p : found) {
    p->info.hash = hash;
    out.push_back(p->info);
    names.push_back(p->info.name);
    reg.by_name.emplace(p->info.name, std::move(p));
  }
  return out;
}

}  // namespace

std::vector<PluginInfo> load_plugins(const std::string& path, const std::string& field) {
  return load_file(path, field, nullptr);
}

const PluginInfo& load_plugin(const std::string& path, PluginKind kind, const std::string& field) {
  const std::vector<PluginInfo> loaded = load_file(path, field, &kind);
  for (const auto& p : loaded)
    if (p.kind == kind) return *find_plugin(kind, p.name);
  // A file of the other kind only: say which, so that the user moves it to its option.
  throw InputError(path, field,
                   no_symbol_rule(kind) + " (it holds the " + to_string(loaded.front().kind) + " plugin '" +
                       loaded.front().name + "')");
}

const PluginInfo* find_plugin(PluginKind kind, const std::string& name) {
  Registry& reg = registry();
  std::lock_guard<std::mutex> lk(reg.m);
  const auto it = reg.by_name.find(name);
  return it == reg.by_name.end() || it->second->info.kind != kind ? nullptr : &it->second->info;
}

std::vector<std::string> plugin_names(PluginKind kind) {
  Registry& reg = registry();
  std::lock_guard<std::mutex> lk(reg.m);
  std::vector<std::string> out;
  for (const auto& [name, p] : reg.by_name)
    if (p->info.kind == kind) out.push_back(name);
  return out;
}

namespace {

template <class Config>
const PluginDescriptor<Config>& descriptor_of(const std::string& name) {
  Registry& reg = registry();
  std::lock_guard<std::mutex> lk(reg.m);
  const auto it = reg.by_name.find(name);
  if (it == reg.by_name.end() || it->second->info.kind != KindOf<Config>::kind)
    throw InputError("<cli>", KindOf<Config>::kind == PluginKind::kPlanner ? "--planner" : "--global",
                     "no " + to_string(KindOf<Config>::kind) + " plugin '" + excerpt(name) + "' is loaded");
  return *static_cast<const PluginDescriptor<Config>*>(it->second->descriptor);
}

// The plugin's code may throw anything while it is configured: bad input of its own
// (InputError, its KEY without prefix) or a fault, both refused as the plugin's.
template <class F>
auto plugin_call(const std::string& name, PluginKind kind, F&& f) {
  const std::string prefix = name + ".";
  try {
    return f();
  } catch (const InputError& e) {
    if (e.file() == "<cli>") throw;  // ours, with the prefix already
    throw InputError("<cli>", e.field().empty() ? name : prefix + e.field(), e.rule());
  } catch (const std::exception& e) {
    throw InputError("<cli>", name, "the " + to_string(kind) + " plugin threw while configured: " + e.what());
  }
}

// The plugin's settings with `overrides` ("<name>.KEY") set and validated.
template <class Config>
std::unique_ptr<Config> configured(const std::string& name, const std::vector<std::pair<std::string, std::string>>& overrides) {
  const PluginDescriptor<Config>& d = descriptor_of<Config>(name);
  constexpr PluginKind kind = KindOf<Config>::kind;
  const std::string prefix = name + ".";
  return plugin_call(name, kind, [&] {
    std::unique_ptr<Config> cfg = d.make_config();
    if (!cfg) throw InputError("<cli>", name, "the " + to_string(kind) + " plugin's make_config returned nothing");
    const auto fields = [&cfg](settings::Visitor& v) { cfg->fields(v); };
    for (const auto& [key, value] : overrides) {
      const std::string k = key.substr(prefix.size());
      if (!settings::set(fields, k, value, "<cli>", prefix)) settings::unknown_key(fields, k, "<cli>", prefix);
    }
    settings::validate(fields, "<cli>", prefix);
    cfg->validate();
    return cfg;
  });
}

// configured(), for settings only: either kind.
std::unique_ptr<PluginConfig> configured_settings(PluginKind kind, const std::string& name,
                                                  const std::vector<std::pair<std::string, std::string>>& overrides) {
  if (kind == PluginKind::kPlanner) return configured<PlannerPluginConfig>(name, overrides);
  return configured<GlobalPathPluginConfig>(name, overrides);
}

nlohmann::ordered_json config_json(const std::string& name, PluginKind kind, PluginConfig& cfg) {
  return plugin_call(name, kind, [&] { return settings::to_json([&cfg](settings::Visitor& v) { cfg.fields(v); }); });
}

}  // namespace

nlohmann::ordered_json plugin_config(PluginKind kind, const std::string& name,
                                     const std::vector<std::pair<std::string, std::string>>& overrides) {
  return config_json(name, kind, *configured_settings(kind, name, overrides));
}

LocalPlannerInstance make_plugin_planner(const std::string& name, const RobotSpec& robot, const std::vector<std::pair<std::string, std::string>>& overrides) {
  auto cfg = configured<PlannerPluginConfig>(name, overrides);
  LocalPlannerInstance out;
  out.config = config_json(name, PluginKind::kPlanner, *cfg);
  // Not plugin_call: a planner that cannot be made is the episode's status (error), as a
  // built-in's would be.
  out.planner = cfg->make_planner(robot);
  if (!out.planner) throw std::runtime_error("planner plugin '" + name + "' made no planner");
  return out;
}

std::unique_ptr<GlobalPathSource> make_plugin_global_source(const std::string& name, const RobotSpec& robot,
                                                            std::uint64_t seed,
                                                            const std::vector<std::pair<std::string, std::string>>& overrides) {
  auto cfg = configured<GlobalPathPluginConfig>(name, overrides);
  // As for a planner: a source that cannot be made is the status of the episode.
  auto source = cfg->make_source(robot, seed);
  if (!source) throw std::runtime_error("global-path plugin '" + name + "' made no source");
  return source;
}

std::vector<settings::Row> plugin_rows(const PluginInfo& p) {
  const std::unique_ptr<PluginConfig> cfg = configured_settings(p.kind, p.name, {});
  return plugin_call(p.name, p.kind, [&] { return settings::rows([&cfg](settings::Visitor& v) { cfg->fields(v); }, p.name + "."); });
}

nlohmann::ordered_json plugin_record(const PluginInfo& p, const std::string& file_as_recorded) {
  return {{"name", p.name},
          {"file", file_as_recorded},
          {"hash", p.hash},
          {"abi_version", p.abi_version},
          {"capbench_version", p.capbench_version}};
}

}  // namespace capbench
