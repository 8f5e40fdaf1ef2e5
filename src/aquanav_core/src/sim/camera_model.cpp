// placeholder: implemented by its owner (see issue tracker)
