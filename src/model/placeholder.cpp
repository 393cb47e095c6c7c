// placeholder so the layer has a translation unit; removed once the layer has sources
