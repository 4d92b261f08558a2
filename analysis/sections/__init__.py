"""The sections of the sweep report, one per kind of campaign (scaling in N and g_r, size
dispersity, the growth protocol): each computes from the campaign layer and renders its part
of the page; none imports another, and the sweep page (analysis.reports.sweep) joins them."""
