#pragma once
// The page's files (dashboard/web), compiled into the executable so that it needs nothing
// at run time but itself.
#include <cstddef>
#include <string_view>

namespace gei::dashboard {

struct WebAsset {
  std::string_view path;          // "/app.js"
  std::string_view content_type;  // "text/javascript; charset=utf-8"
  std::string_view body;
};

// nullptr when there is no such file.
const WebAsset* findWebAsset(std::string_view path);

}  // namespace gei::dashboard
