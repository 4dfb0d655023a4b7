"""fricxr.plot"""
