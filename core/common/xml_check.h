#pragma once
// A strict well-formedness check for XML files (tag balance, one root element, nothing but
// comments and white space after it). urdfdom's parser stops at the end of the root element and
// silently accepts what follows, e.g. a duplicated </robot>; this check rejects it.
#include <filesystem>
#include <string>

namespace geomatch {

// Throws geomatch::Error "<path>: malformed XML at line N: <problem>".
void CheckXmlWellFormed(const std::string& text, const std::filesystem::path& path);

}  // namespace geomatch
