# Reference-side parts without alignment: each hypothesis's boxes used at their own place in the query.
#   python -m lcdicd_zoo eval methods=[lcdicd] +reference_parts=identity
defaults: [parts, _self_]
alignment: identity
