"""fricxr.dma"""
