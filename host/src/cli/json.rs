//! Scene files: `--json FILE` expanded into flags, `--write-json` of every
//! effective option, and [`scene_from_json`] for library users.

use super::scene::scene_of;
use super::{Cli, Command};
use crate::error::{Error, Result};
use clap::Parser;
use hisplat_core::Scene;

/// Expands `--json FILE` into the flags it holds, before parsing; flags the
/// command line gives itself are not overridden.
pub(crate) fn expand_json(args: Vec<String>) -> Result<Vec<String>> {
    // `--json=FILE` is `--json FILE`.
    let args: Vec<String> = args
        .into_iter()
        .flat_map(|a| match a.strip_prefix("--json=") {
            Some(file) => vec!["--json".to_string(), file.to_string()],
            None => vec![a],
        })
        .collect();
    let Some(at) = args.iter().position(|a| a == "--json") else {
        return Ok(args);
    };
    let file = args
        .get(at + 1)
        .ok_or_else(|| Error::usage("--json needs a file"))?;
    let text = std::fs::read_to_string(file).map_err(|e| Error::usage(format!("{file}: {e}")))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::usage(format!("{file}: {e}")))?;
    let obj = v
        .as_object()
        .ok_or_else(|| Error::usage(format!("{file}: expected a JSON object of options")))?;
    // Short aliases (e.g. -o) come from the CLI's own definition.
    let cmd = <Cli as clap::CommandFactory>::command();
    let short_of = |long: &str| {
        cmd.get_subcommands()
            .flat_map(|c| c.get_arguments())
            .find(|a| a.get_long() == Some(long))
            .and_then(|a| a.get_short())
            .map(|c| format!("-{c}"))
    };
    let given = |key: &str| {
        let long = format!("--{key}");
        let short = short_of(key);
        args.iter()
            .any(|a| a == &long || a.starts_with(&format!("{long}=")) || Some(a) == short.as_ref())
    };
    // Every key must be a flag of the command the file is given to.
    let command = args
        .iter()
        .skip(1)
        .map(String::as_str)
        .find(|a| cmd.find_subcommand(a).is_some())
        .unwrap_or("render");
    // (The global flags, e.g. --max-memory, are the command's too: a file
    // written with them must replay.)
    let known: Vec<&str> = cmd
        .find_subcommand(command)
        .into_iter()
        .flat_map(|c| c.get_arguments())
        .chain(cmd.get_arguments())
        .filter_map(|a| a.get_long())
        .collect();
    if let Some(key) = obj.keys().find(|k| !known.contains(&k.as_str())) {
        return Err(Error::usage(format!(
            "{file}: unknown option `{key}` (not a flag of `hisplat {command}`)"
        )));
    }
    let extra = json_flags(obj, &given).map_err(|e| Error::usage(format!("{file}: {e}")))?;
    // `--json FILE` stays, so the command knows the file it read.
    let mut out = args[..at + 2].to_vec();
    out.extend(extra);
    out.extend_from_slice(&args[at + 2..]);
    Ok(out)
}

/// The flags a scene file's options stand for, leaving out those `given`
/// says the command line has.
pub(crate) fn json_flags(
    obj: &serde_json::Map<String, serde_json::Value>,
    given: &dyn Fn(&str) -> bool,
) -> Result<Vec<String>> {
    let mut extra = Vec::new();
    for (key, value) in obj {
        let flag = format!("--{key}");
        if given(key) || key == "json" || key == "write-json" {
            continue;
        }
        match value {
            serde_json::Value::Bool(true) => extra.push(flag),
            serde_json::Value::Bool(false) | serde_json::Value::Null => {}
            serde_json::Value::String(s) => extra.extend([flag, s.clone()]),
            serde_json::Value::Number(n) => extra.extend([flag, n.to_string()]),
            _ => {
                return Err(Error::usage(format!(
                    "option `{key}` must be a string, number or boolean"
                )))
            }
        }
    }
    Ok(extra)
}

/// The scene a scene file (`hisplat render --write-json`) describes, with
/// every option the file leaves out at its default. Reads no volume.
pub fn scene_from_json(text: &str) -> Result<Scene> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(Error::usage)?;
    let obj = v
        .as_object()
        .ok_or_else(|| Error::usage("expected a JSON object of options"))?;
    let mut args = vec!["hisplat".to_string(), "render".to_string()];
    args.extend(json_flags(obj, &|_| false)?);
    match Cli::try_parse_from(args).map_err(Error::usage)?.command {
        Command::Render(a) => scene_of(&a),
        _ => Err(Error::usage("not a render scene")),
    }
}

/// Options a given one stands in for: their defaults are not written
/// beside it (a scene file with both would be refused on replay).
/// (`--tf-points` has no default: a file without it gets `--tf auto`.)
const SUPERSEDED: [(&str, &str); 2] = [("view", "azimuth"), ("view", "elevation")];

/// Every option of the `render` subcommand as `{flag: value}`.
pub(crate) fn options_json(m: &clap::ArgMatches) -> serde_json::Value {
    let mut map = serde_json::Map::new();
    let present = |id: &str| m.try_get_raw(id).is_ok_and(|v| v.is_some());
    for id in m.ids() {
        let key = id.as_str().replace('_', "-");
        if key == "json" || key == "write-json" {
            continue;
        }
        if SUPERSEDED
            .iter()
            .any(|&(by, what)| what == id.as_str() && present(by))
        {
            continue;
        }
        let Ok(Some(raw)) = m.try_get_raw(id.as_str()) else {
            continue;
        };
        let vals: Vec<String> = raw.map(|v| v.to_string_lossy().into_owned()).collect();
        let value = match vals.as_slice() {
            [one] if one == "true" => serde_json::Value::Bool(true),
            [one] if one == "false" => serde_json::Value::Bool(false),
            [one] => serde_json::Value::String(one.clone()),
            _ => continue,
        };
        map.insert(key, value);
    }
    serde_json::Value::Object(map)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::args::MethodArg;
    use hisplat_core::Method;
    use std::path::PathBuf;

    #[test]
    fn scene_files_describe_scenes() {
        let s = scene_from_json(
            r#"{"method": "intermediate", "slices": 3, "azimuth": 12.5, "shading": "off"}"#,
        )
        .unwrap();
        assert_eq!(
            (s.method, s.camera.azimuth),
            (Method::Intermediate { slices: 3 }, 12.5)
        );
        assert!(s.shading.is_none());
        assert_eq!(scene_from_json("{}").unwrap().method, Method::Fast);
        for bad in [
            "[]",
            "{\"slices\": [1]}",
            "{\"method\": \"teapot\"}",
            "{\"size\": \"0x0\"}",
            "{",
        ] {
            assert!(scene_from_json(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn scene_files_expand_into_flags_and_explicit_flags_win() {
        let dir = std::env::temp_dir().join(format!("hisplat-json-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("s.json");
        std::fs::write(&f, r#"{"method": "fast", "azimuth": 40, "shading": "off", "absorption-only": true, "big-endian": false, "output": "a.png"}"#).unwrap();
        let args: Vec<String> = [
            "hisplat",
            "render",
            "--json",
            f.to_str().unwrap(),
            "-o",
            "b.png",
            "--azimuth",
            "7",
        ]
        .map(String::from)
        .to_vec();
        let out = expand_json(args).unwrap();
        let cli = <Cli as clap::Parser>::try_parse_from(&out).unwrap();
        let Command::Render(a) = cli.command else {
            panic!("not render")
        };
        assert!(matches!(a.method, MethodArg::Fast));
        assert_eq!(a.azimuth, 7.0, "the command line wins");
        assert_eq!(
            a.output,
            Some(PathBuf::from("b.png")),
            "-o counts as --output"
        );
        assert!(a.absorption_only && !a.big_endian);
        std::fs::write(&f, r#"{"size": [1, 2]}"#).unwrap();
        let args = ["hisplat", "render", "--json", f.to_str().unwrap()]
            .map(String::from)
            .to_vec();
        assert!(expand_json(args).unwrap_err().to_string().contains("size"));
        // An unknown key names the file and the key.
        std::fs::write(&f, r#"{"bogus": 1}"#).unwrap();
        let args = ["hisplat", "render", "--json", f.to_str().unwrap()]
            .map(String::from)
            .to_vec();
        let e = expand_json(args).unwrap_err().to_string();
        assert!(e.contains("bogus") && e.contains("s.json"), "{e}");
        // Global flags, as --write-json writes them, are known too.
        std::fs::write(&f, r#"{"max-memory": "2G", "azimuth": 5}"#).unwrap();
        let args = ["hisplat", "render", "--json", f.to_str().unwrap()]
            .map(String::from)
            .to_vec();
        let out = expand_json(args).unwrap();
        assert!(
            <Cli as clap::Parser>::try_parse_from(&out).is_ok(),
            "{out:?}"
        );
        // --json=FILE is --json FILE.
        std::fs::write(&f, r#"{"azimuth": 40}"#).unwrap();
        let eq = format!("--json={}", f.to_str().unwrap());
        let out = expand_json(["hisplat", "render", &eq].map(String::from).to_vec()).unwrap();
        let cli = <Cli as clap::Parser>::try_parse_from(&out).unwrap();
        let Command::Render(a) = cli.command else {
            panic!("not render")
        };
        assert_eq!(a.azimuth, 40.0, "--json=FILE was ignored");
        std::fs::remove_dir_all(&dir).ok();
    }
}
