# Writes a C++ source holding the dashboard's web files, so the binary
# serves its page from anywhere. Run as:
#   cmake -DOUT=<file.cc> -DWEB_DIR=<dir> "-DWEB_FILES=<a.html;b.js>" -P this
set(body "")
set(table "")
set(index 0)
foreach(name IN LISTS WEB_FILES)
  get_filename_component(ext "${name}" LAST_EXT)
  if(ext STREQUAL ".html")
    set(type "text/html; charset=utf-8")
  elseif(ext STREQUAL ".js" OR ext STREQUAL ".mjs")
    set(type "text/javascript; charset=utf-8")
  elseif(ext STREQUAL ".css")
    set(type "text/css; charset=utf-8")
  elseif(ext STREQUAL ".svg")
    set(type "image/svg+xml")
  else()
    message(FATAL_ERROR "no content type known for web file ${name}")
  endif()
  file(READ "${WEB_DIR}/${name}" hex HEX)
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${hex}")
  string(APPEND body "constexpr char kFile${index}[] = {${bytes} '\\0'};\n")
  string(APPEND table "      {\"/${name}\", \"${type}\", {kFile${index}, sizeof(kFile${index}) - 1}},\n")
  math(EXPR index "${index} + 1")
endforeach()
file(WRITE "${OUT}.tmp" "// Generated from services/dashboard/web/ by embed_web.cmake.
#include \"services/dashboard/web_assets.h\"

namespace simcov::dashboard {
namespace {
${body}}  // namespace

const std::vector<WebAsset>& EmbeddedWebAssets() {
  static const std::vector<WebAsset> kAssets = {
${table}  };
  return kAssets;
}

const WebAsset* FindWebAsset(std::string_view path) {
  if (path == \"/\") path = \"/index.html\";
  for (const WebAsset& asset : EmbeddedWebAssets()) {
    if (asset.path == path) return &asset;
  }
  return nullptr;
}

}  // namespace simcov::dashboard
")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
