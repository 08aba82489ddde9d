a: &a [*a]
name: *a
