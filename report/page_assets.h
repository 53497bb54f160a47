// The page's template, style and script, embedded at build time from report/page.html,
// page.css and page.js (report/embed_assets.cmake) so that the executable needs no data files.
#pragma once

namespace twopass {

extern const char* const kReportPageHtml;
extern const char* const kReportPageCss;
extern const char* const kReportPageScript;

}  // namespace twopass
