#pragma once
// OpenDSS import: the subset of the language the IEEE test feeders use (see
// issue 3). Anything it does not understand is an InputError naming the file,
// the line and the word, never a silent skip.
#include <filesystem>
#include <string>

#include "common/feeder/FeederModel.h"

namespace gei::feeder {

// Loads `file` and everything it Redirects/Compiles (paths relative to the
// including file), then checks the circuit (buses exist, phases exist, line
// codes exist). Throws InputError.
FeederModel loadDss(const std::filesystem::path& file);

// Same, for text held in memory; `file_name` is used in messages and `dir`
// resolves relative Redirect/Compile/Buscoords paths.
FeederModel parseDss(const std::string& text, const std::string& file_name,
                     const std::filesystem::path& dir);

// OpenDSS inline arithmetic: "(0.00625 7 * 1 +)" (RPN) or a plain number.
// Throws InputError with `where` in the message on a bad expression.
double evalDssNumber(const std::string& value, const std::string& where);

}  // namespace gei::feeder
