// Registry: loading, ABI checks, and that a node keeps its library alive.
#include "host/registry.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace driftflow {
namespace {

std::string bad(const std::string& name) {
  return std::string(BAD_PLUGIN_DIR) + "/" + name + ".so";
}

TEST(Registry, LoadsAGoodPluginAndItsDescription) {
  const auto plugin = LoadedPlugin::load(std::string(TEST_PLUGIN_DIR) + "/fault_filter.so");
  EXPECT_EQ(plugin->info().name, "test_fault");
  EXPECT_EQ(plugin->info().role(), NodeRole::kFilter);
  ASSERT_EQ(plugin->info().ports.size(), 2u);
  EXPECT_EQ(plugin->info().ports[0].name, "in");
}

TEST(Registry, RefusesALibraryWithoutAbiSymbol) {
  try {
    LoadedPlugin::load(bad("no_abi"));
    FAIL() << "loaded a library without driftflow_abi_version";
  } catch (const RegistryError& e) {
    EXPECT_NE(std::string(e.what()).find("no_abi.so"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no driftflow_abi_version"), std::string::npos);
  }
}

TEST(Registry, RefusesAnotherAbiVersionNamingBoth) {
  try {
    LoadedPlugin::load(bad("wrong_abi"));
    FAIL() << "loaded a library with ABI 999";
  } catch (const RegistryError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("wrong_abi.so"), std::string::npos) << what;
    EXPECT_NE(what.find("ABI version 999"), std::string::npos) << what;
    EXPECT_NE(what.find("expects " + std::to_string(kAbiVersion)), std::string::npos) << what;
  }
}

TEST(Registry, RefusesALibraryWithoutFactory) {
  try {
    LoadedPlugin::load(bad("no_factory"));
    FAIL() << "loaded a library without a factory";
  } catch (const RegistryError& e) {
    EXPECT_NE(std::string(e.what()).find("missing export driftflow_describe"), std::string::npos)
        << e.what();
  }
}

TEST(Registry, ReportsBadLibrariesInAFolderAndKeepsTheGoodOnes) {
  const Registry registry({BAD_PLUGIN_DIR, TEST_PLUGIN_DIR});
  EXPECT_EQ(registry.problems().size(), 3u);
  EXPECT_NE(registry.find("test_fault"), nullptr);
  EXPECT_NE(registry.find("file_source"), nullptr) << "build-tree plugins are on the path";
}

TEST(Registry, SearchPathPutsPluginPathFirstThenEnvironment) {
  ::setenv("DRIFTFLOW_PLUGIN_PATH", "/env/one:/env/two", 1);
  const Registry registry({"/first"});
  ::unsetenv("DRIFTFLOW_PLUGIN_PATH");
  const auto& path = registry.search_path();
  ASSERT_GE(path.size(), 4u);
  EXPECT_EQ(path[0], "/first");
  EXPECT_EQ(path[1], "/env/one");
  EXPECT_EQ(path[2], "/env/two");
  EXPECT_EQ(path[3], DRIFTFLOW_PLUGIN_DIR);
}

TEST(Registry, SuggestsCloseNames) {
  const Registry registry = testing::test_registry();
  const auto close = registry.close_names("file_sorce");
  ASSERT_FALSE(close.empty());
  EXPECT_EQ(close.front(), "file_source");
}

// The classic Boost.DLL crash: the library is unloaded while an object made
// by it lives. A NodeInstance holds the library, so dropping every other
// reference must leave the node fully usable.
TEST(Registry, NodeKeepsItsLibraryLoadedAfterRegistryAndPluginAreGone) {
  NodeInstance instance;
  {
    const Registry registry = testing::test_registry();
    auto plugin = registry.find("test_fault");
    ASSERT_NE(plugin, nullptr);
    Params params("n", plugin->info().params, {});
    instance = plugin->create(params);
  }
  ASSERT_TRUE(instance.node);
  EXPECT_EQ(instance.library.use_count(), 1) << "the instance is the last owner";
  struct NullContext : Context {
    OutputBatch allocate(const Output<Samples>&, std::size_t samples,
                         std::uint32_t channels) override {
      return pool.allocate(samples, channels);
    }
    OutputBatch modify(const Output<Samples>&, const Batch& in) override {
      return pool.copy_of(in);
    }
    OutputBatch allocate_like(const Output<Samples>&, const Batch& in) override {
      return pool.shaped_like(in);
    }
    void emit(const Output<Samples>&, OutputBatch) override { ++batches; }
    void forward(const Output<Samples>&, const Batch&) override { ++batches; }
    void emit(const Output<Model>&, const msg::ModelUpdate&) override {}
    bool connected(const Input<Samples>&) const override { return true; }
    bool connected(const Input<Model>&) const override { return true; }
    bool connected(const Output<Samples>&) const override { return true; }
    bool connected(const Output<Model>&) const override { return true; }
    const std::filesystem::path& output_dir() override { return dir; }
    bool stop_requested() const override { return false; }
    void mark_partial(const std::string&) override {}
    void log(const std::string&) override {}
    const std::string& node_name() const override { return name; }
    BatchPool pool;
    std::filesystem::path dir;
    std::string name = "n";
    int batches = 0;
  } ctx;
  OutputBatch filled = ctx.pool.allocate(1, 1);
  filled.values()[0] = 1.0;
  const BatchPtr batch = filled.release();
  instance.node->on_batch(0, *batch, ctx);  // virtual call into the library
  EXPECT_EQ(ctx.batches, 1);
  instance = NodeInstance();  // destroys the node, then unloads the library
  EXPECT_FALSE(instance.node);
}

}  // namespace
}  // namespace driftflow
