#pragma once
// Where the project's own data files live (subjects/, musclemodels/, experiments/, data/).
// No file is read implicitly from the working directory: the root is the source tree the
// binary was built from, unless the user passes --root (or a test passes another root).
#include <filesystem>
#include <string>

namespace longjump {

/// The project root: the source directory compiled into the binary.
std::filesystem::path defaultProjectRoot();

/// Folder with the external recordings (../shared/data beside the checkout by default);
/// may not exist: callers check and report or skip.
std::filesystem::path defaultSharedDataDir();

/// Resolves a subject name ("amputee") or a path ("my/athlete.toml") to a subject file.
/// Throws InputError listing the known subjects when neither exists.
std::filesystem::path resolveSubjectFile(const std::string& nameOrPath,
                                         const std::filesystem::path& root);

/// The same for experiments (experiments/NAME.toml).
std::filesystem::path resolveExperimentFile(const std::string& nameOrPath,
                                            const std::filesystem::path& root);

}  // namespace longjump
