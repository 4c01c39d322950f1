// The dashboard page (services/dashboard/web/), compiled into the binary by
// embed_web.cmake so that simcov-dashboard serves it from anywhere.
#ifndef SIMCOV_SERVICES_DASHBOARD_WEB_ASSETS_H_
#define SIMCOV_SERVICES_DASHBOARD_WEB_ASSETS_H_

#include <string_view>
#include <vector>

namespace simcov::dashboard {

struct WebAsset {
  std::string_view path;          // URL path, e.g. "/app.js"
  std::string_view content_type;  // e.g. "text/javascript; charset=utf-8"
  std::string_view data;          // file contents
};

// Every file of web/; "/index.html" is also served as "/".
const std::vector<WebAsset>& EmbeddedWebAssets();

// The asset for a URL path ("/" means "/index.html"); nullptr if none.
const WebAsset* FindWebAsset(std::string_view path);

}  // namespace simcov::dashboard

#endif  // SIMCOV_SERVICES_DASHBOARD_WEB_ASSETS_H_
