"""mptsc-gen"""
