"""Structured optimal control: stage Functions, the HPIPM QP, Gauss-Newton SQP and the real-time iteration."""
