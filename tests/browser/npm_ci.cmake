# Installs the browser test's npm packages from package-lock.json unless
# they are there already. Run as: cmake -DDIR=<tests/browser> -P this
if(NOT EXISTS /usr/bin/chromium)
  message(FATAL_ERROR "/usr/bin/chromium is missing: apt-get install chromium")
endif()
if(EXISTS "${DIR}/node_modules/playwright-core/package.json")
  return()
endif()
find_program(NPM npm REQUIRED)
execute_process(COMMAND ${NPM} ci --no-audit --no-fund
                WORKING_DIRECTORY "${DIR}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "npm ci in ${DIR} failed (${rc})")
endif()
