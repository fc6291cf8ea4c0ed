recipe: evil
tree: !!python/object/apply:os.system ["echo pwned"]
# expect: 2:7 YAML tag not allowed: tag 'tag:yaml.org,2002:python/object/apply:os.system' (only plain data is accepted)
