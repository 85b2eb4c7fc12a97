"""Whole studies built from runs, tables and figures (`make paper`)."""
