// grainscale/report.hpp — renders plans (plan.hpp) and substitute searches (matcher.hpp) as a
// readable text, one JSON document (keys: docs/report.md), Markdown (pipe tables), or one
// self-contained HTML file (inline CSS and SVG, no external assets) with two charts drawn here:
// an Ashby-style log-log chart of Y/(1-nu^2) against density for the whole database with the
// target line Y/(1-nu^2) = K' rho, and the restitution against impact speed of the original and
// the best candidates.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "grainscale/matcher.hpp"
#include "grainscale/plan.hpp"
#include "grainscale/scene.hpp"

namespace grainscale {

/// Version of the JSON report layout (docs/report.md).
constexpr int kReportSchemaVersion = 1;

enum class ReportFormat { text, json, markdown, html };
const char* to_string(ReportFormat format);
/// "text", "json", "markdown", "html"; empty for anything else.
std::optional<ReportFormat> report_format_from_string(const std::string& name);

std::string render_plan(const Plan& plan, ReportFormat format);

/// `grainscale match` output: the `top` best candidates as a table or one JSON document.
std::string render_match(const Scene& scene, const MatchResult& result, std::size_t top, bool json);

/// The two charts as standalone SVG documents (also embedded in the HTML report).
std::string ashby_chart_svg(const Plan& plan);
std::string restitution_chart_svg(const Plan& plan);

}  // namespace grainscale
