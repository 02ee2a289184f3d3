// Where the models are found (rigsense/core/model_files.hpp): $RIGSENSE_MODEL_DIR first, then the
// install tree's data folder, then the source tree's models/; a model's own variable overrides all.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "rigsense/core/errors.hpp"
#include "rigsense/core/model_files.hpp"
#include "scratch_dir.hpp"
#include "tree_paths.hpp"

namespace fs = std::filesystem;
using rigsense::find_model;
using rigsense::model_search_dirs;

namespace {

/// Sets (or unsets) an environment variable for one scope, restoring it after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, std::optional<std::string> value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value)
      setenv(name, value->c_str(), 1);
    else
      unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

const std::string kLandmarks = "landmarks/sdm_fgnet.rsm";

}  // namespace

TEST(ModelFiles, SearchTheInstallTreeThenTheProgramsOwnPrefixThenTheSourceTree) {
  ScopedEnv no_dir("RIGSENSE_MODEL_DIR", std::nullopt);
  const auto dirs = model_search_dirs();
  ASSERT_EQ(dirs.size(), 3u);
  EXPECT_EQ(fs::path(dirs[0]).filename(), "models");
  EXPECT_EQ(fs::path(dirs[0]).parent_path().filename(), "rigsense");  // <datadir>/rigsense/models
  // beside this test program as if it were installed: <its folder>/../share/rigsense/models
  const fs::path program = fs::read_symlink("/proc/self/exe");
  EXPECT_EQ(fs::path(dirs[1]),
            (program.parent_path() / ".." / fs::path(dirs[0]).parent_path().parent_path().filename() /
             "rigsense" / "models")
                .lexically_normal());
  EXPECT_EQ(fs::path(dirs[2]), fs::path(rigsense::testing::source_dir()) / "models");
}

TEST(ModelFiles, TheModelDirVariableComesFirstAndAModelsOwnVariableOverridesEverything) {
  const fs::path dir = rigsense::testing::process_scratch_dir("model_files") / "models";
  fs::create_directories(dir / "landmarks");
  fs::copy_file(fs::path(rigsense::testing::source_dir()) / "models" / kLandmarks, dir / kLandmarks,
                fs::copy_options::overwrite_existing);
  ScopedEnv model_dir("RIGSENSE_MODEL_DIR", dir.string());
  ScopedEnv own("RIGSENSE_TEST_OWN_MODEL", std::nullopt);
  EXPECT_EQ(model_search_dirs().front(), dir.string());
  EXPECT_EQ(fs::path(find_model("RIGSENSE_TEST_OWN_MODEL", kLandmarks, false, "landmark model", "hint")),
            dir / kLandmarks);
  // A folder is found as a folder, and a file is not taken for one.
  EXPECT_EQ(fs::path(find_model("RIGSENSE_TEST_OWN_MODEL", "landmarks", true, "landmarks", "hint")),
            dir / "landmarks");
  EXPECT_THROW(find_model("RIGSENSE_TEST_OWN_MODEL", kLandmarks, true, "landmarks", "hint"),
               rigsense::FileError);
  const fs::path own_file = fs::path(rigsense::testing::source_dir()) / "models" / kLandmarks;
  ScopedEnv set_own("RIGSENSE_TEST_OWN_MODEL", own_file.string());
  EXPECT_EQ(find_model("RIGSENSE_TEST_OWN_MODEL", kLandmarks, false, "landmark model", "hint"),
            own_file.string());
}

TEST(ModelFiles, AMissingModelNamesEveryPlaceTriedAndTheHint) {
  ScopedEnv no_dir("RIGSENSE_MODEL_DIR", std::nullopt);
  ScopedEnv own("RIGSENSE_TEST_OWN_MODEL", std::nullopt);
  try {
    find_model("RIGSENSE_TEST_OWN_MODEL", "nothing/here.onnx", false, "the thing", "run scripts/fetch-it");
    FAIL() << "no error";
  } catch (const rigsense::FileError& e) {
    const std::string what = e.what();
    for (const auto& dir : model_search_dirs())
      EXPECT_NE(what.find((fs::path(dir) / "nothing/here.onnx").string()), std::string::npos) << what;
    EXPECT_NE(what.find("run scripts/fetch-it"), std::string::npos) << what;
    EXPECT_NE(what.find("RIGSENSE_TEST_OWN_MODEL"), std::string::npos) << what;
  }
  ScopedEnv bad_own("RIGSENSE_TEST_OWN_MODEL", "/nonexistent/model.rsm");
  EXPECT_THROW(find_model("RIGSENSE_TEST_OWN_MODEL", kLandmarks, false, "landmark model", "hint"),
               rigsense::FileError);
}
