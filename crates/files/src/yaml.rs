//! The one YAML reader policy of the project (a bag's `metadata.yaml`, ROS 2 parameter
//! files): plain YAML without aliases. A few hundred bytes of nested aliases expand to
//! gigabytes (the "billion laughs": 553 bytes of `metadata.yaml` aborted after 8 s), and
//! neither kind of file has a use for them.

pub use yaml_rust2::Yaml;

/// The documents of `text`, or where and why it is refused. The events are scanned first,
/// which expands nothing; only then is the text loaded.
pub fn load_plain(text: &str) -> Result<Vec<Yaml>, String> {
    let mut parser = yaml_rust2::parser::Parser::new_from_str(text);
    loop {
        match parser.next_token() {
            Ok((yaml_rust2::parser::Event::StreamEnd, _)) => break,
            Ok((yaml_rust2::parser::Event::Alias(_), mark)) => {
                return Err(format!(
                    "an alias (*name) at line {}, column {}: aliases are not taken",
                    mark.line(),
                    mark.col() + 1
                ));
            }
            Ok(_) => {}
            Err(e) => return Err(e.to_string()),
        }
    }
    yaml_rust2::YamlLoader::load_from_str(text).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aliases_are_refused_before_anything_expands() {
        let mut laughs =
            String::from("a: &a [\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\"]\n");
        for k in 1..10u8 {
            let (me, prev) = ((b'a' + k) as char, (b'a' + k - 1) as char);
            laughs += &format!(
                "{me}: &{me} [*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev}]\n"
            );
        }
        let e = load_plain(&laughs).unwrap_err();
        assert!(e.contains("an alias (*name) at line 2, column"), "{e}");
        assert_eq!(load_plain("a: [1, 2]\n").unwrap().len(), 1);
    }
}
