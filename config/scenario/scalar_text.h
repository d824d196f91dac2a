#pragma once
// Numbers as scenario and formation files write them, parsed strictly (the whole text, no
// hex floats): no YAML here, so the CLI and the loader read arguments by the same rules.

#include <string>

namespace swarm {

/// A real number, or YAML's special floats (.nan, .inf, -.inf and their spellings).
bool ParseDoubleText(const std::string& text, double* value);
/// A base-10 integer.
bool ParseLongText(const std::string& text, long* value);
/// An angle: a number, or "pi", "pi/2", "-5pi/6", "5*pi/6", "0.25pi".
/// Returns false when the text is none of those.
bool ParseAngleText(const std::string& text, double* value);

}  // namespace swarm
