"""The reports: each computes its rows from the campaign layer, then renders them. No report
imports another, except the sweep page that joins the sections of a sweep."""
