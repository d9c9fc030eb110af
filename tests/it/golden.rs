//! The golden-file suite (`tests/golden/`): one test per case, run through
//! the same runner as `rsx test`, so `cargo test print_format` runs one
//! case and a failure names it. The list below must be exactly the cases
//! the runner finds (`every_case_is_listed` says what to add or remove);
//! a case is named by its file (`type_ = "type.rsx"` where the name is a
//! Rust keyword; a scenario case names its `.toml`). Also: `rsx test` and
//! `--bless` on the command line.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Runs one case; panics with the runner's report unless it passed.
fn case(rel: &str) {
    let path = root().join(rel);
    let result = rsx::golden::check_case(&path, false);
    if result.status != rsx::golden::Status::Passed {
        let summary = rsx::golden::Summary {
            results: vec![result],
        };
        panic!("\n{}", summary.report());
    }
}

macro_rules! case_file {
    ($name:ident) => {
        concat!(stringify!($name), ".rsx")
    };
    ($name:ident $file:literal) => {
        $file
    };
}

macro_rules! golden_cases {
    ($($dir:ident { $($name:ident $(= $file:literal)?),* $(,)? })*) => {
        $(
            mod $dir {
                $(
                    #[test]
                    fn $name() {
                        super::case(concat!(stringify!($dir), "/", case_file!($name $($file)?)));
                    }
                )*
            }
        )*
        /// Every case listed above, as a path below tests/golden.
        const LISTED: &[&str] = &[
            $($(concat!(stringify!($dir), "/", case_file!($name $($file)?)),)*)*
        ];
    };
}

golden_cases! {
    builtins {
        abs, assert, error, float, floor_ceil_round, int, keys_has, len, min_max, pos_prop, print,
        push_pop, random_bounds, random_seed7, random_seed7_again, random_seed8, range, sensor,
        sqrt, str, synchronize, time, type_ = "type.rsx",
        remove,
    }
    compile {
        annotate, empty_warning, forever, inline_macro, loops_functions, motion_error, nested_macros,
        no_file_writes, plain_macro, prints_not_in_script, refuse_clock, refuse_sensor, rename,
        synchronize_wait, value_words,
        refuse_caught, refuse_clock_caught, refuse_write_caught,
    }
    errors {
        arity, arity_runtime, bad_escape, block_header_error, by_maxpos, call_non_function, computed_servo,
        macro_arguments,
        const_reassign, const_redeclare, deep_recursion, digout_list, division_by_zero,
        duplicate_definitions, duplicate_servo, error_in_macro, for_range_types,
        hint_assign_in_condition, hint_elseif, import_cycle, import_cycle_three, import_missing,
        imported_syntax_error,
        index_out_of_range, int_literal_2_63, int_overflow, jumps_outside, lex_bad_char, lex_bad_escape,
        lex_int_too_large, lex_unterminated_string, macro_parameters, macro_self_direct,
        macro_self_indirect, macro_self_through_func, maxspd_zero, misplaced_parts, misread_numbers,
        missing_key, module_name_taken, module_not_imported, motion_by_out_of_range,
        motion_out_of_range, mutual_recursion, names_as_spelled, nan_compare, nested_definitions_twice,
        nested_too_deeply,
        power_out_of_range, runtime_names_as_spelled, servo_out_of_range, servo_zero_and_digout,
        state_words, syntax_in_block, syntax_many, syntax_unclosed, truncated_bracket,
        truncated_catch, truncated_else, unclosed_paren, undeclared,
        wait_negative, wrong_types,
        for_never_ends,
        import_then_let, let_then_import,
        arity_func,
        syntax_and_names,
        hint_operators, hint_words, missing_inner_end, else_if, unclosed_bracket_next_line, declared_later, runtime_messages,
    }
    lang {
        arithmetic, assign_targets, bare_names, break_continue, case_insensitive, closures,
        comments, cyclic_structures, deep_values, equality, for_in, for_negative_step, for_range, func_recursion,
        func_values, hello, hoisting, hoisting_nested, if_chain, import_file, keywords_as_keys, lambda_in_brackets,
        let_const, line_continuation, lists_maps, long_chains, macro_motion, macros, min_int,
        nested_funcs,
        numbers, one_line_blocks, precedence, print_format, repeat_negative, separators,
        string_escapes, strings, truthiness, try_catch, while_loop, every_escape,
        let_again,
        float_divmod, int_float_compare,
        hoisting_before_let,
        servo_then_bracket,
        no_effect_warning,
    }
    qlearn {
        bad_shape, bare_keys, determinism, determinism_seed0, draw, errors, load_errors, matrix,
        navigate_example, normalize, options, paper_matrix, path_best, path_loop, rooms, save_load,
        table, trap, tutorial,
    }
    rascal {
        all_valid_emit, crlf_lines, i01_pause, i02_wait_negative, i03_wait_fraction,
        i04_wait_missing, i05_move_type, i06_by_maxpos, i07_digout_state, i07b_digout_state_value,
        i08_duplicate_servo, i09_duplicate_digout, i10_misplaced_end, i11_macro_recursion,
        i12_nested_macro, i13_forget, i14_unknown_macro, i15_command_across_lines, i16_power_150,
        i17_maxspd_0, i18_missing_comma, i19_two_spaces, i20_movearm, i20b_movearm_macro, i21_aux,
        i22_servo_7, timing_trace, v01_move_all_initpos, v02_jump_maxpos, v03_list_and_by,
        v04_three_groups, v05_minpos_maxpos_words, v06_maxspd_all, v07_accel_decel, v08_accdec,
        v09_soft_limits, v10_initpos_default, v11_p0pos, v12_invert, v13_digout_pulse,
        v14_digout_all, v15_power, v16_wait_zero, v17_macro_repeat, v18_one_line_macro,
        v19_forward_reference, v20_nested_calls, v21_case_insensitive, v22_layout,
        v23_repeat_forever, v24_comma_spaces, v25_colon_separator, v26_restart, unary_plus,
        keyword_macro_name, wait_too_long, compile_long_wait,
    }
    plain {
        count_plus_zero = "count_plus_zero.rbx", dup_macro = "dup_macro.rbx",
        dup_macro_case = "dup_macro_case.rbx", i16 = "i16.rbx", i20 = "i20.rbx",
        kw_for = "kw_for.rbx", kw_if = "kw_if.rbx", kw_let = "kw_let.rbx", kw_try = "kw_try.rbx",
        missing_end = "missing_end.rbx", missing_end_called = "missing_end_called.rbx",
        missing_end_called_macro_after = "missing_end_called_macro_after.rbx",
        name_2x = "name_2x.rbx", name_a_b = "name_a_b.rbx", nested_called = "nested_called.rbx",
        nested_outer = "nested_outer.rbx", nod_3_4 = "nod_3_4.rbx", nod_plus = "nod_plus.rbx",
        nod_tab = "nod_tab.rbx", nod_two_spaces = "nod_two_spaces.rbx", nod_x = "nod_x.rbx",
        own_colon_macro = "own_colon_macro.rbx", own_cols = "own_cols.rbx",
        own_crlf = "own_crlf.rbx", own_end_args = "own_end_args.rbx",
        own_recursion_deep = "own_recursion_deep.rbx", own_unicode_err = "own_unicode_err.rbx",
        pod_script = "pod_script.rbxScript", top_dance = "top_dance.rbx",
        top_pause = "top_pause.rbx", uncalled_dance = "uncalled_dance.rbx",
        uncalled_mutual = "uncalled_mutual.rbx", uncalled_pause = "uncalled_pause.rbx",
        uncalled_two_words = "uncalled_two_words.rbx", v21 = "v21.rbx", v24 = "v24.rbx",
        wait_1_5 = "wait_1_5.rbx", wait_1e3 = "wait_1e3.rbx", wait_21474837 = "wait_21474837.rbx",
        wait_42949673 = "wait_42949673.rbx", wait_bare = "wait_bare.rbx",
        wait_bare_line = "wait_bare_line.rbx", wait_bare_tab = "wait_bare_tab.rbx",
        wait_minus = "wait_minus.rbx", wait_plus = "wait_plus.rbx",
        wait_plus_alone = "wait_plus_alone.rbx", wait_x_after = "wait_x_after.rbx",
        macro_dotted_i = "macro_dotted_i.rbx",
        pod_script_xml_declaration = "pod_script_xml_declaration.rbxScript",
    }
    robot {
        accdec, arm_trace, digout_state, err_accel_range, err_by_range, err_by_word,
        err_invert_value, err_limit_physical, err_minpos_above_max, err_p0pos_range,
        err_position_range, err_position_type, err_power_range, err_prop_name, err_rate_range,
        err_sensor_range, err_servo_range, err_servo_twice, err_servo_type, err_servo_zero,
        err_unpowered, err_wait_negative, float_rounding, jump_timing, light_sensor, accel_decel_differ, world_counter_turn,
        macro_recursion_runtime, move_coordinated, move_speed, move_timing, pinned, pod_file,
        posval_words, props_defaults, props_set, restart_initpos, synchronize_time, trace_label,
        wait_timing, walker_trace, world_errors, world_file, world_map,
    }
    scenario {
        busy = "busy.toml", cement = "cement.toml", fault = "fault.toml", pingpong = "pingpong.toml",
        report_every = "report_every.toml", robot_error = "robot_error.toml", start = "start.toml",
        sync_fault = "sync_fault.toml", three_agents = "three_agents.toml",
    }
}

#[test]
fn every_case_is_listed() {
    let found = rsx::golden::collect(&[root()]).expect("tests/golden is readable");
    let found: Vec<String> = found
        .iter()
        .map(|p| p.strip_prefix(root()).unwrap_or(p).display().to_string())
        .collect();
    let missing: Vec<&String> = found.iter().filter(|f| !LISTED.contains(&f.as_str())).collect();
    let extra: Vec<&&str> = LISTED.iter().filter(|l| !found.iter().any(|f| f == *l)).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "add these cases to golden_cases! in tests/it/golden.rs: {missing:?}\nremove these (no such case): {extra:?}"
    );
}

/// Every expectation file belongs to a case (a renamed or removed case
/// leaves none behind, and a scenario's robot programs have none).
#[test]
fn no_expectation_file_without_its_case() {
    let cases = rsx::golden::collect(&[root()]).expect("tests/golden is readable");
    let mut stray = Vec::new();
    let mut dirs = vec![root()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).expect("readable").flatten() {
            let p = entry.path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n != "data") {
                    dirs.push(p);
                }
                continue;
            }
            let is_expectation = p.extension().is_some_and(|e| {
                ["stdout", "stderr", "rbx", "trace", "exit"]
                    .iter()
                    .any(|x| e == *x)
            });
            let owned = cases.iter().any(|c| c.with_extension("") == p.with_extension(""));
            if is_expectation && !owned {
                stray.push(p.display().to_string());
            }
        }
    }
    assert!(stray.is_empty(), "expectation files without a case: {stray:?}");
}

/// `rsx test DIR` on the command line: a case without expectations is
/// unchecked and fails the run; `--bless` writes its files; then it
/// passes, and a changed output fails with a difference.
#[test]
fn rsx_test_and_bless_on_the_command_line() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let case = dir.path().join("hello.rsx");
    std::fs::write(&case, "print(\"hello\")\n").expect("write the case");
    let rsx = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_rsx"))
            .arg("test")
            .args(args)
            .arg(dir.path())
            .env("NO_COLOR", "1")
            .output()
            .expect("rsx runs");
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
        )
    };
    let (code, out) = rsx(&[]);
    assert_eq!(code, Some(1), "{out}");
    assert!(
        out.contains("UNCHECKED") && out.contains("no expectations: run with --bless"),
        "{out}"
    );
    assert!(out.contains("0 passed, 0 failed, 1 unchecked"), "{out}");

    let (code, out) = rsx(&["--bless"]);
    assert_eq!(code, Some(0), "{out}");
    assert!(out.contains("1 blessed"), "{out}");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("hello.stdout"))
            .ok()
            .as_deref(),
        Some("hello\n")
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("hello.exit"))
            .ok()
            .as_deref(),
        Some("0\n")
    );
    assert!(
        !dir.path().join("hello.stderr").exists(),
        "an empty stream has no file"
    );

    let (code, out) = rsx(&[]);
    assert_eq!(
        (code, out.trim_end()),
        (Some(0), "1 passed, 0 failed, 0 unchecked")
    );

    std::fs::write(&case, "print(\"hello\")\nprint(1 / 0)\n").expect("change the case");
    let (code, out) = rsx(&[]);
    assert_eq!(code, Some(1), "{out}");
    assert!(
        out.contains("FAIL") && out.contains("stderr should be empty"),
        "{out}"
    );
    assert!(out.contains("exit differs"), "{out}");
    assert!(out.contains("0 passed, 1 failed, 0 unchecked"), "{out}");
}
