#pragma once
// The monitor's page (page.html, embedded by the build): served from
// memory, it loads nothing from elsewhere.
namespace monitor {
extern const char* const kPageHtml;
}
